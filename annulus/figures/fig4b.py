"""Fig. 4b: residual hoop strain at the outer rim against m²t²/(1+w)² (Eq. bendingStrain).

Samples span the paper's (t, w) grid (Methods) with m in 7..35.  The paper's runs kept the
m that appeared spontaneously; the quasi-static path here keeps the imposed mode, so each
sample imposes its m (listed in :data:`SAMPLES`, chosen so m grows as t falls, like the
spontaneous one).  Two strain measures are reported: the FvK hoop strain of the outermost
element ring (what the FvK energy sees) and the 3-D bond-length change of the node ring just
inside the rim, which is the paper's measure ("change in azimuthal bond lengths along a
material circle slightly inside r = 1 + w").  Each sample also reports the curvature part
of that bond measure (:func:`ring_measures`): the chord-versus-arc shortening its ring shows
with no strain at all, on our mesh and at the paper's node spacing (docs/figures.md, Fig. 4b).
In exact kinematics the paper's measure is taken on material circles of the reference sheet
(:func:`material_circle`, :func:`circle_measures`, :func:`depth_profile`): their length
strain without chord error, their bond strain at a given node spacing, and the profile of the
rim's boundary layer (docs/hoop_strain.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..observe.measurements import deformed_points, reference_heights
from .common import (
    Size,
    coarse_note,
    final_state,
    line_fit,
    pyplot,
    row,
    run_cases,
    sample_scene,
    write_outputs,
)

#: (w, t, m); the first six are the ``--quick`` set; the slowest (thin and wide) come last.
#: They include the samples of Fig. 4a (0.33, 2.67e-4, 25), 4c's profiles (1, 6.67e-4, 25)
#: and (0.33, 2.67e-3, 7), Fig. 5 (1, 6.67e-4, 25), S5b (0.33, 1.33e-3, 10) and Fig. 3
#: (1.67, 1.33e-3, 20): the quick set is those runs and (0.67, 1.33e-3, 14).
SAMPLES = (
    (0.33, 1.33e-3, 10), (0.33, 2.67e-3, 7), (0.67, 1.33e-3, 14), (1.0, 6.67e-4, 25),
    (1.67, 1.33e-3, 20), (0.33, 2.67e-4, 25),
    (0.33, 6.67e-4, 15), (0.67, 2.67e-3, 10), (0.67, 6.67e-4, 20),
    (1.0, 2.67e-3, 12), (1.0, 1.33e-3, 18), (0.67, 2.67e-4, 30), (1.67, 2.67e-3, 14),
    (1.0, 2.67e-4, 35), (1.67, 6.67e-4, 28), (1.67, 1.33e-4, 35),
)
PAPER_PREFACTOR = 0.24
#: The paper's largest element size, "≈ 0.01" (SI, FEM details: its coarsest mesh, w = 1.67,
#: 1400 elements around a circle): the node spacing of its bond-length measure at most.
PAPER_SPACING = 0.01


def cases(size: Size) -> list[dict]:
    """The scenes of the first ``size.samples`` samples."""
    return [sample_scene(w, t, m, size) for w, t, m in SAMPLES[: size.samples]]


def polyline_curvature(points: np.ndarray) -> np.ndarray:
    """Curvature at every node of a closed polyline ``(3, n)``: that of the circle through the
    node and its two neighbours, ``4 area / (a b c)``."""
    before, after = np.roll(points, 1, axis=1), np.roll(points, -1, axis=1)
    a = np.linalg.norm(points - before, axis=0)
    b = np.linalg.norm(after - points, axis=0)
    c = np.linalg.norm(after - before, axis=0)
    twice_area = np.linalg.norm(np.cross(points - before, after - points, axis=0), axis=0)
    return 2.0 * twice_area / (a * b * c)


def chord_strain(reference: np.ndarray, deformed: np.ndarray) -> float:
    r"""The mean bond strain a closed node ring shows from its curvature alone.

    A bond of chord ``c`` on a curve of curvature ``κ`` spans the arc
    ``c (1 + κ² c²/24 + ...)``, so the bond-length measure of
    :func:`annulus.observe.observables.material_length_strain` reads, for a ring whose
    material length is unchanged, ``-(κ² c² - κ₀² c₀²)/24`` per bond (deformed against
    reference chord and curvature, each bond at the mean curvature of its two nodes),
    averaged over the bonds as that measure averages them:

    .. math:: \epsilon_{\rm chord} = -\frac1{24n}\sum_i
              \left(\bar\kappa_i^2 c_i^2 - \bar\kappa_{0,i}^2 c_{0,i}^2\right).

    The bond-length measure of a ring is then its material hoop strain plus this.

    Parameters
    ----------
    reference, deformed : ndarray, shape (3, n)
        Node positions of the closed ring, in order.

    Returns
    -------
    float
    """
    def term(points: np.ndarray) -> np.ndarray:
        kappa = polyline_curvature(points)
        chord = np.linalg.norm(np.roll(points, -1, axis=1) - points, axis=0)
        return (0.5 * (kappa + np.roll(kappa, -1))) ** 2 * chord**2

    return float(-np.mean(term(deformed) - term(reference)) / 24.0)


def ring_measures(record: dict) -> dict:
    """The curvature part of the bond-length measure on the node ring just inside the rim.

    Returns
    -------
    dict
        ``chord``: :func:`chord_strain` of the ring (the part of ``bond_strain_theta_outer``
        that is the ring's curvature, not strain); ``kappa_sq``: the ring's mean squared
        curvature over the bonds less the reference circle's ``1/r²``; ``chord_at_paper``:
        ``-kappa_sq h²/24`` at the paper's node spacing ``h =`` :data:`PAPER_SPACING`, the
        curvature part the paper's measure would carry on this ring (a lower bound when the
        mesh rounds the crests, which lowers ``kappa_sq``).
    """
    setup, x = final_state(record)
    j = setup.scene.n_r - 1
    flat = np.vstack([setup.mesh.p, np.zeros(setup.mesh.p.shape[1])])
    reference, ring = setup.full_ring(flat, j), setup.full_ring(deformed_points(setup, x), j)
    kappa = polyline_curvature(ring)
    radius = float(np.hypot(*reference[:2, 0]))
    kappa_sq = float(np.mean((0.5 * (kappa + np.roll(kappa, -1))) ** 2) - radius**-2)
    return {"chord": chord_strain(reference, ring), "kappa_sq": kappa_sq,
            "chord_at_paper": -kappa_sq * PAPER_SPACING**2 / 24}


# -- the material circle in exact kinematics -------------------------------------------------

#: Exponents (p, q) of the 21 monomials ξ^p η^q of degree <= 5, the Argyris quintic.
_MONOMIALS = [(p, d - p) for d in range(6) for p in range(d, -1, -1)]
#: Gauss-Legendre points per span of a ring integral (the circle between two of its crossings
#: with mesh edges, where the field is one quintic): the arc-length integrand is smooth there.
RING_GAUSS_POINTS = 8
#: Depths below the outer rim of the material circles of :func:`ring_depth_series`.
RING_DEPTHS = (0.01, 0.02, 0.04, 0.08, 0.16)
#: Node spacings of the bond-length measure in :func:`material_circle`: the paper's 0.01
#: with half and twice it, to show the chord part's ``h²`` law.
BOND_SPACINGS = (0.02, PAPER_SPACING, 0.005)


def _monomials(xi: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """``∂ξ^dx ∂η^dy`` of every monomial of :data:`_MONOMIALS` at points ``xi`` ``(2, ...)``."""
    out = []
    for p, q in _MONOMIALS:
        if p < dx or q < dy:
            out.append(np.zeros(xi.shape[1:]))
            continue
        c = math.perm(p, dx) * math.perm(q, dy)
        out.append(c * xi[0] ** (p - dx) * xi[1] ** (q - dy))
    return np.array(out)


def _element_quintics(setup, x: np.ndarray, cells: np.ndarray) -> tuple:
    """The displacement of state ``x`` on elements ``cells`` as quintics in local coordinates.

    scikit-fem's Argyris basis (``ElementGlobal``) evaluates a power basis in global
    coordinates through an inverted Vandermonde matrix of condition number up to about 5e12
    on the 24-per-wavelength mesh: on the final state of Fig. 5's sample there, the field it
    evaluates jumps across element edges by up to 2e-6 in value and 4e-6 in gradient
    (median 6e-7), the size of the hoop strain measured here pointwise, although the jumps
    average out along a circle (circle strains from it and from this agree to 1e-9).  This
    rebuilds each element's quintic from its 21 DOFs (values, first and second derivatives
    at the vertices, normal derivatives at the edge midpoints, with the normals of
    :meth:`~annulus.engine.exact.ExactSpace.facet_normals`) in the coordinates
    ``ξ = (X - centroid)/s``, ``s`` the longest edge, where the 21 x 21 system is well
    conditioned (condition number about 1e4), so the field read is C¹ to rounding.

    Returns
    -------
    centre : ndarray, shape (2, n)
    s : ndarray, shape (n,)
    coefficients : ndarray, shape (3, n, 21)
        Of the monomials :data:`_MONOMIALS` in ``ξ``, one row per displacement component.
    """
    centre, s, matrix, scale = _local_systems(setup, cells)
    dofs = setup.space.split(x) * setup.space.scale  # scikit-fem's DOFs: derivatives in X
    rhs = dofs[:, setup.space.basis.element_dofs[:, cells]] * scale[None]  # (3, 21, n)
    coefficients = np.linalg.solve(matrix[None], np.moveaxis(rhs, -1, 1)[..., None])[..., 0]
    return centre, s, coefficients


def _local_systems(setup, cells: np.ndarray) -> tuple:
    """Each element's Argyris functionals applied to the monomials in ``ξ`` (``(n, 21, 21)``).

    Returns the centroids ``(2, n)``, the longest edges ``s`` ``(n,)``, the matrices and the
    factors ``s^k`` ``(21, n)`` that turn scikit-fem's DOFs (``k``-th derivatives in ``X``)
    into derivatives in ``ξ``.
    """
    mesh = setup.mesh
    vertices = mesh.p[:, mesh.t[:, cells]]  # (2, 3, n)
    centre = vertices.mean(axis=1)
    edges = vertices - np.roll(vertices, -1, axis=1)
    s = np.linalg.norm(edges, axis=0).max(axis=0)
    local = (vertices - centre[:, None]) / s
    normals = setup.space.facet_normals()[:, mesh.t2f[:, cells]]  # (2, 3 edges, n)
    rows, scale = [], []
    for k in range(3):  # vertex functionals: u, u_x, u_y, u_xx, u_xy, u_yy
        for (dx, dy), order in (((0, 0), 0), ((1, 0), 1), ((0, 1), 1), ((2, 0), 2),
                                ((1, 1), 2), ((0, 2), 2)):
            rows.append(_monomials(local[:, k], dx, dy))
            scale.append(s**order)
    for k, (a, b) in enumerate(((0, 1), (1, 2), (0, 2))):  # normal derivatives at midpoints
        mid = 0.5 * (local[:, a] + local[:, b])
        rows.append(normals[0, k] * _monomials(mid, 1, 0) + normals[1, k] * _monomials(mid, 0, 1))
        scale.append(s)
    return centre, s, np.moveaxis(np.array(rows), -1, 0), np.array(scale)


def ring_points(setup, x: np.ndarray, radius: float,
                theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deformed positions and tangents of the material circle ``|X| = radius`` at angles ``theta``.

    Exact kinematics only: the state holds the three components of ``u`` (Argyris, C¹), and
    ``φ = X + u`` is the deformed 3-D position.

    Parameters
    ----------
    setup : ExactInnerLame
    x : ndarray
        State vector.
    radius : float
        Reference radius of the circle, inside the mesh's outer polygon.
    theta : ndarray, shape (n,)
        Angles within the mesh (a sector's ``[0, setup.angle]``).

    Returns
    -------
    position : ndarray, shape (3, n)
        ``φ`` at the points.
    tangent : ndarray, shape (3, n)
        ``∂φ/∂θ``, of length ``radius`` for an unstrained circle.
    """
    # The outer rim is a polygon: its chords' midpoints lie at r cos(half a column); a
    # circle touching them is on the boundary to rounding, so keep 1e-9 inside.
    inner = setup.radii[0]
    outer = setup.radii[-1] * np.cos(setup.angle / (2 * setup.columns)) * (1 - 1e-9)
    if not inner <= radius <= outer:
        raise ValueError(f"the circle r = {radius:g} leaves the mesh, which holds the circles "
                         f"{inner:g} <= r <= {outer:.6g} (its outer rim is a polygon)")
    X = radius * np.array([np.cos(theta), np.sin(theta)])
    cells = setup.mesh.element_finder(mapping=setup.space.basis.mapping)(*X)
    centre, s, coefficients = _element_quintics(setup, x, cells)
    xi = (X - centre) / s
    value = np.einsum("cnk,kn->cn", coefficients, _monomials(xi, 0, 0))
    grad = np.stack([np.einsum("cnk,kn->cn", coefficients, _monomials(xi, *d)) / s
                     for d in ((1, 0), (0, 1))], axis=1)  # (3, 2, n)
    along = radius * np.array([-np.sin(theta), np.cos(theta)])  # ∂X/∂θ
    position = np.vstack([X, np.zeros(theta.size)]) + value
    tangent = np.vstack([along, np.zeros(theta.size)]) + np.einsum("cin,in->cn", grad, along)
    return position, tangent


def _crossings(setup, radius: float) -> np.ndarray:
    """Sorted angles in ``[0, setup.angle]`` where the circle meets a mesh edge, with both ends.

    Between two of them the circle stays in one element, where the field is one quintic.
    """
    p, f = setup.mesh.p, setup.mesh.facets
    a, d = p[:, f[0]], p[:, f[1]] - p[:, f[0]]
    # |a + s d|² = r²: a quadratic in s; keep the roots on the edge, s in [0, 1].
    qa, qb, qc = np.sum(d * d, axis=0), 2 * np.sum(a * d, axis=0), np.sum(a * a, axis=0) - radius**2
    disc = qb**2 - 4 * qa * qc
    ok = disc >= 0
    roots = [(-qb[ok] + sign * np.sqrt(disc[ok])) / (2 * qa[ok]) for sign in (-1.0, 1.0)]
    a, d = a[:, ok], d[:, ok]
    angles = []
    for s in roots:
        on = (s >= -1e-12) & (s <= 1 + 1e-12)
        point = a[:, on] + s[on] * d[:, on]
        angles.append(np.arctan2(point[1], point[0]))
    theta = np.concatenate(angles) % (2 * np.pi)
    if setup.copies == 1:
        theta = np.concatenate([theta, [0.0, 2 * np.pi]])
    else:
        theta = np.concatenate([theta[theta <= setup.angle + 1e-12], [0.0, setup.angle]])
    return np.unique(np.clip(theta, 0.0, setup.angle))


def reference_circle(setup, radius: float,
                     theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stress-free positions and tangents of the circle ``|X| = radius`` at angles ``theta``.

    The stress-free sheet is ``φ₀ = X + w₀ e_z`` with the smooth imperfection ``w₀`` the exact
    energy measures its strain from (:class:`~annulus.engine.exact.ExactProblem`); flat when
    the scene has none.
    """
    X = radius * np.array([np.cos(theta), np.sin(theta)])
    along = radius * np.array([-np.sin(theta), np.cos(theta)])
    height, slope = np.zeros(theta.size), np.zeros(theta.size)
    if setup.w0_field is not None:
        value, grad, _ = setup.w0_field(X)
        height, slope = np.asarray(value, float), np.sum(np.asarray(grad, float) * along, axis=0)
    return np.vstack([X, height]), np.vstack([along, slope])


def _bond_strain(reference: np.ndarray, deformed: np.ndarray, angle: float) -> float:
    """Mean bond strain of a sector's node ring, closed onto its first node rotated by ``angle``."""
    c, s = np.cos(angle), np.sin(angle)

    def chords(points: np.ndarray) -> np.ndarray:
        first = points[:, 0]
        closing = np.array([c * first[0] - s * first[1], s * first[0] + c * first[1], first[2]])
        return np.linalg.norm(np.diff(np.column_stack([points, closing]), axis=1), axis=0)

    return float(np.mean(chords(deformed) / chords(reference)) - 1.0)


def material_circle(setup, x: np.ndarray, radius: float,
                    spacings: tuple[float, ...] = BOND_SPACINGS,
                    gauss: int = RING_GAUSS_POINTS) -> dict:
    r"""Length strain, Green hoop strain and node-ring bond strains of one material circle.

    The material circle ``|X| = r``, stress-free at ``φ₀`` (:func:`reference_circle`) and
    deformed to ``φ`` (:func:`ring_points`), has the lengths ``L₀ = ∫ |∂φ₀/∂θ| dθ`` and
    ``L = ∫ |∂φ/∂θ| dθ`` (Gauss-Legendre on every span between the circle's crossings with
    mesh edges, where the field is one quintic).  Its length strain ``L/L₀ - 1`` is the
    paper's bond-length measure without the chord error (infinitely many nodes); it is the
    mean over ``L₀`` of ``√(1 + 2 E_θθ) - 1``, with the Green hoop strain
    ``E_θθ = (|∂φ/∂θ|² - |∂φ₀/∂θ|²) / (2 |∂φ₀/∂θ|²)``, so it equals the mean ``E_θθ`` to
    ``O(E²)``.  The bond-length measure
    (:func:`annulus.observe.observables.material_length_strain`) on ``n`` nodes of the circle
    at spacing ``h`` (``n = round(rΘ/h)`` nodes at the angles ``(i + ½) Θ/n`` of the sector
    ``Θ``, the last bond closing onto the first node rotated by ``Θ``, as the cyclic ties
    make the state) is that length strain plus its chord part, to leading order
    ``-(⟨κ²⟩ - ⟨κ₀²⟩) h²/24`` (:func:`chord_strain`).

    Returns
    -------
    dict
        ``radius``; ``length`` (``L/L₀ - 1``); ``green`` (mean ``E_θθ`` over ``L₀``);
        ``bond``: ``{h: bond-length strain at spacing h}``; ``chord``: ``{h: bond - length}``.
    """
    breaks = _crossings(setup, radius)
    breaks = breaks[np.concatenate([[True], np.diff(breaks) > 1e-13])]
    nodes, weights = np.polynomial.legendre.leggauss(gauss)
    left, width = breaks[:-1], np.diff(breaks)
    theta = (left[:, None] + 0.5 * width[:, None] * (nodes + 1)).ravel()
    weight = (0.5 * width[:, None] * weights).ravel()
    speed_sq = np.sum(ring_points(setup, x, radius, theta)[1] ** 2, axis=0)
    speed0_sq = np.sum(reference_circle(setup, radius, theta)[1] ** 2, axis=0)
    length0 = np.sum(weight * np.sqrt(speed0_sq))
    length = float(np.sum(weight * np.sqrt(speed_sq)) / length0 - 1.0)
    green = float(np.sum(weight * np.sqrt(speed0_sq) * 0.5 * (speed_sq / speed0_sq - 1.0))
                  / length0)
    bond = {}
    for h in spacings:
        n = max(3, round(radius * setup.angle / h))
        at = (np.arange(n) + 0.5) * setup.angle / n
        bond[h] = _bond_strain(reference_circle(setup, radius, at)[0],
                               ring_points(setup, x, radius, at)[0], setup.angle)
    return {"radius": float(radius), "length": length, "green": green, "bond": bond,
            "chord": {h: b - length for h, b in bond.items()}}


def circle_measures(record: dict) -> dict:
    """The material circles of an exact run's final state (:func:`material_circle`).

    Returns
    -------
    dict
        ``node_ring``: :func:`material_circle` of the circle through the node ring just
        inside the rim (the ring of ``bond_strain_theta_outer``); ``depths``: ``{d: length
        strain}`` of the circles at the depths :data:`RING_DEPTHS` below the rim;
        ``bond_mesh``: the bond-length strain of the node ring itself measured from its
        stress-free positions ``(X, w₀)``; ``imperfection_part``: ``bond_strain_theta_outer``
        (measured from the flat ``(X, 0)``) less ``bond_mesh``, the stress-free ring's own
        length excess over the flat one, which is not strain.
    """
    setup, x = final_state(record)
    j, w = setup.scene.n_r - 1, setup.scene.w
    points = deformed_points(setup, x)
    flat = np.vstack([setup.mesh.p, np.zeros(setup.mesh.p.shape[1])])
    stress_free = np.vstack([setup.mesh.p, reference_heights(setup)])
    ring = setup.ring(j)
    bond_mesh = _bond_strain(stress_free[:, ring], points[:, ring], setup.angle)
    bond_flat = _bond_strain(flat[:, ring], points[:, ring], setup.angle)
    return {"node_ring": material_circle(setup, x, float(setup.radii[j])),
            "depths": {d: material_circle(setup, x, 1 + w - d, spacings=())["length"]
                       for d in RING_DEPTHS},
            "profile": depth_profile(setup, x),
            "bond_mesh": bond_mesh, "imperfection_part": bond_flat - bond_mesh}


def depth_profile(setup, x: np.ndarray, step: float = 1e-3, deepest: float = 0.1) -> dict:
    """The length strain of the material circles from the rim inward (the rim's boundary layer).

    Circles every ``step`` of depth below the outer rim down to ``deepest`` (at most half the
    width); the shallowest lies just inside the rim's polygon.  The free rim is stretched and
    the circles below it compressed: the profile crosses zero at ``zero_depth`` (linear
    interpolation; None if it does not change sign) and is most compressed, ``peak``, at
    ``peak_depth``.

    Returns
    -------
    dict
        ``depth`` and ``length`` (lists), ``rim`` (the shallowest circle's), ``zero_depth``,
        ``peak``, ``peak_depth``.
    """
    w = setup.scene.w
    outer = setup.radii[-1] * np.cos(setup.angle / (2 * setup.columns)) * (1 - 2e-9)
    radii = np.minimum(1 + w - np.arange(step, min(deepest, w / 2) + step / 2, step), outer)
    depth = 1 + w - radii
    length = np.array([material_circle(setup, x, r, spacings=())["length"] for r in radii])
    k = int(np.argmin(length))
    negative = np.flatnonzero((length[:-1] >= 0) & (length[1:] < 0))
    zero = None
    if negative.size:
        i = negative[0]
        zero = float(depth[i] + length[i] / (length[i] - length[i + 1]) * (depth[i + 1] - depth[i]))
    return {"depth": depth.tolist(), "length": length.tolist(), "rim": float(length[0]),
            "zero_depth": zero, "peak": float(length[k]), "peak_depth": float(depth[k])}


def _fit(x: np.ndarray, y: np.ndarray) -> dict:
    """log-log line (slope, error) and the slope-1 prefactor exp(mean log(y/x)) (error)."""
    loglog = line_fit(np.log(x), np.log(y))
    log_ratio = np.log(y / x)
    prefactor = float(np.exp(log_ratio.mean()))
    err = float(prefactor * log_ratio.std(ddof=1) / np.sqrt(x.size))
    return {"slope": loglog["slope"], "slope_err": loglog["slope_err"],
            "prefactor": prefactor, "prefactor_err": err,
            "prefactor_free_slope": float(np.exp(loglog["intercept"]))}


def _sign_count(values) -> str:
    values = list(values)
    return f"{sum(v < 0 for v in values)} of {len(values)} compressed"


def make(out: Path, size: Size) -> dict:
    """Run the samples and draw Fig. 4b into ``out``.

    In exact kinematics the figure adds the paper's measure without its chord error: the
    length strain of the material circle through the node ring just inside the rim
    (:func:`material_circle`), and the same circle's bond-length strain at the paper's node
    spacing :data:`PAPER_SPACING`, with its chord part; and the circles' length strains at
    the depths :data:`RING_DEPTHS` (``fig4b.json``, ``samples[i]["circle"]``).
    """
    records = run_cases(cases(size), out)
    exact = size.kinematics == "exact"
    samples = []
    for record in records:
        p, last = record["params"], record["steps"][-1]
        sample = {"w": p["w"], "t": p["t"], "m": last["m"],
                  "m_imposed": int(p["imperfection"].split()[1]),
                  "delta": last["delta"],
                  "x": (last["m"] * p["t"] / (1 + p["w"])) ** 2,
                  "y": abs(last["bond_strain_theta_outer"]),
                  "y_fvk": abs(last["strain_theta_outer"]),
                  "sign_bond": float(np.sign(last["bond_strain_theta_outer"])),
                  "sign_fvk": float(np.sign(last["strain_theta_outer"])),
                  **ring_measures(record), "folder": record["folder"]}
        if exact:
            sample["circle"] = circle_measures(record)
            ring = sample["circle"]["node_ring"]
            sample["length"], sample["bond_paper"] = ring["length"], ring["bond"][PAPER_SPACING]
            sample["peak"] = sample["circle"]["profile"]["peak"]
        samples.append(sample)
    x = np.array([s["x"] for s in samples])
    # The strain the energy sees: FvK's hoop strain, or the Green strain in exact mode.
    own = "Green hoop strain, outermost element ring" if exact else "FvK hoop strain"
    # key: (sample key, its sign's key or None when signed, table label, legend label)
    series = {} if exact else {"bond": ("y", "sign_bond", "bond length",
                                        "bond length (paper's measure)")}
    series["fvk"] = ("y_fvk", "sign_fvk", own, own)
    if exact:
        series["length"] = ("length", None, "node ring's circle, length strain",
                            "length strain of the node ring's material circle "
                            "(paper's measure, no chord error)")
        series["peak"] = ("peak", None, "most compressed circle below the rim",
                          "most compressed material circle below the rim")
        series["bond_paper"] = ("bond_paper", None,
                                f"node ring's circle, bond length at spacing {PAPER_SPACING:g}",
                                f"bond length at spacing {PAPER_SPACING:g} on that circle "
                                "(paper's measure)")
    values = {key: np.array([s[k] * (s[sign] if sign else 1.0) for s in samples])
              for key, (k, sign, _, _) in series.items()}
    fits = {key: _fit(x, np.abs(v)) for key, v in values.items()}
    plt = pyplot()
    fig = plt.figure(figsize=(6.0, 6.5))
    ax = fig.add_axes((0.13, 0.42, 0.83, 0.52))  # the legend goes below, in the figure
    xs = np.geomspace(x.min() / 1.5, x.max() * 1.5, 20)
    markers = {"bond": "o", "fvk": "s", "length": "o", "peak": "^", "bond_paper": "d"}
    for key, (_, _, _, label) in series.items():
        marker = markers[key]
        fit, v = fits[key], values[key]
        (dots,) = ax.loglog(x, np.abs(v), marker, mfc="none", label=label)
        ax.loglog(x[v < 0], -v[v < 0], marker, color=dots.get_color())
        ax.loglog(xs, fit["prefactor"] * xs, "-", color=dots.get_color(), lw=0.8,
                  label=f"  slope-1 fit: {fit['prefactor']:.3g} x (free slope "
                        f"{fit['slope']:.2f} ± {fit['slope_err']:.2f})")
    ax.loglog(xs, PAPER_PREFACTOR * xs, "k-", lw=1.5, label="paper: 0.24 x")
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel(r"$m^2 t^2/(1+w)^2$")
    ax.set_ylabel(r"$|\epsilon_{\theta\theta}^{\rm resid}|$ (filled: compressed)")
    ax.set_title(f"Residual hoop strain at the outer rim, Δ = {samples[0]['delta']:.3g}")
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    notes = {
        "fvk": "the strain the energy sees" + ("" if exact else (
            "; the mean over one element ring of a strain that changes sign in the rim's "
            "boundary layer, not mesh-converged (docs/hoop_strain.md)")),
        "bond": "FvK keeps only the leading in-plane terms, so a 3-D bond length is not what "
                "it holds small",
        "length": "chord part removed: Gauss quadrature of |∂φ/∂θ| against the stress-free "
                  "circle",
        "peak": "the compression peak of the rim's boundary layer (fig4b.depth_profile)",
        "bond_paper": "chord part included, as the paper's nodes carry it"}
    comparison = []
    for key, (_, _, label, _) in series.items():
        fit = fits[key]
        resolved = size.resolves_energy or key == "bond"
        note = _sign_count(values[key]) + "; " + notes[key]
        comparison += [
            row(f"slope ({label})", 1.0, f"{fit['slope']:.3g} ± {fit['slope_err']:.2g}",
                "log-log least squares of the magnitude over all samples; " + note
                if resolved else coarse_note(size), resolved=resolved),
            row(f"prefactor ({label})", PAPER_PREFACTOR,
                f"{fit['prefactor']:.3g} ± {fit['prefactor_err']:.2g}",
                f"slope fixed to 1; ratio to the paper {fit['prefactor'] / PAPER_PREFACTOR:.2f}"
                if resolved else coarse_note(size), resolved=resolved)]
    comparison.append(row("samples", "not stated", len(samples),
                          "paper's (t, w) grid, m in 7..35"))
    if exact:
        chord = [s["circle"]["node_ring"]["chord"][PAPER_SPACING] for s in samples]
        comparison.append(row(
            f"chord part of the bond-length measure at node spacing {PAPER_SPACING:g}",
            "not given (its largest element ≈ 0.01)",
            f"{min(chord):.2g} to {max(chord):.2g}",
            "bond strain at that spacing less the circle's length strain, on the node ring's "
            "circle of each sample"))
    comparison.append(row(
        f"curvature part of a bond-length measure at node spacing {PAPER_SPACING:g}",
        "not given (its largest element ≈ 0.01)",
        f"{min(s['chord_at_paper'] for s in samples):.2g} to "
        f"{max(s['chord_at_paper'] for s in samples):.2g}",
        "−⟨κ²⟩h²/24 of the ring just inside the rim (chord shorter than arc): what the "
        "paper's node measure reads on a ring curved like ours with no strain at all"))
    if exact:  # the circles at fixed depths below the rim, each over all samples
        depth = {d: np.array([s["circle"]["depths"][d] for s in samples]) for d in RING_DEPTHS}
        fits["depths"] = {d: {**_fit(x, np.abs(v)), "compressed": int(np.sum(v < 0))}
                          for d, v in depth.items()}
    data = {"samples": samples, "fit": _fit(x, np.array([s["y"] for s in samples])),
            "fit_fvk": fits["fvk"], "fits": fits,
            "paper_measure": "length" if exact else "bond",
            "y": f"|bond-length hoop strain|, y_fvk: |{own}|"
                 + ("; length: signed length strain of the node ring's circle, bond_paper: "
                    "signed bond strain on it at the paper's spacing" if exact else "")}
    return write_outputs(out, "4b", "residual hoop strain against m²t²/(1+w)²", fig, data,
                         comparison, size, records)
