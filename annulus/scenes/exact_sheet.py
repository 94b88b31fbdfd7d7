"""The inner-Lamé scene in geometrically exact kinematics (``kinematics = "exact"``).

The sheet is the (sector of the) annulus of :class:`~annulus.scenes.sheet.AnnularSheet`,
with the three components of the displacement ``u = phi - X`` in Argyris
(:class:`annulus.engine.exact.ExactSpace`) and the energy of
:class:`annulus.engine.exact.ExactProblem`.  The stress-free imperfection is the
reference ``phi0 = X + w0 e_z`` of the smooth field :func:`smooth_imperfection`.

Inner rim (``r = 1``), by the scene key ``rim``:

``"inner-lame"``
    drawn onto the cylinder of radius ``1 - Delta``: at every rim vertex the in-plane
    components take the values of the exact field ``u = -Delta e_r`` and its derivative
    along the rim, ``e_theta . grad u = Delta (sin theta, -cos theta)``
    (:func:`draw_rim_onto_cylinder`).  Their derivatives across the rim and the second
    derivatives stay free, as FvK's P3 membrane leaves ``du/dr`` free: on the polygonal
    rim, fixing the gradient along both adjacent chords would prescribe ``du/dr`` too.
    ``u_z`` is free; the rigid vertical translation is removed by a zero mean of the rim
    vertices' ``u_z`` (as FvK's ``Constraints.zero_mean``; also for ``"slip"``).
``"clamped"``
    the same in-plane conditions, and ``u_z`` held at the reference: ``u_z = w0`` and
    ``grad u_z = grad w0`` at the rim vertices, ``du_z/dn = dw0/dn`` at the rim's edge
    midpoints (:func:`clamp_rim_deflection`); the second derivatives of ``u_z`` stay free
    (fixing them would prescribe the rim moment).
``"slip"``
    FvK's ``u . e_r = -Delta`` only, and its derivative along the rim, at every rim vertex
    (:func:`slide_rim_on_cylinder`): the rim may slide along the cylinder and lift off;
    one vertex is pinned against the rigid rotation.

A sector is identified across its cuts by :func:`cyclic_ties`, which rotate the in-plane
components and their derivative DOFs and carry ``u_z``'s as a scalar field's.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..engine.constraints import AffineConstraint, Constraints
from ..engine.exact import ExactProblem, ExactSpace
from ..engine.mesh import annulus, graded
from .buckling import vertex_values
from .imperfections import eigenmode, random_series
from .inner_lame import InnerLame
from .rims import tie_direction
from .scene import Scene
from .symmetry import Tie

#: Rows of the Argyris nodal DOFs (scikit-fem's order): value, gradient, Hessian.
VALUE, GRADIENT, HESSIAN = 0, (1, 2), (3, 4, 5)


def smooth_imperfection(scene: Scene):
    """The stress-free deflection ``w0`` of ``scene`` as a smooth field with derivatives.

    The field of :func:`annulus.scenes.imperfections.imperfection_field` as a sum of
    separable terms ``a f(r) S(theta)``: ``mode M`` is ``A t f(r) cos(M theta)`` with the
    cone profile ``f = (1 + (r - 1)/w)/2``; ``random`` the normalised random series times
    ``A t f(r)``; ``eigen M`` and ``eigen`` ``A t F(r) cos(m theta)`` with ``F`` the radial
    profile of the FvK buckling mode (:func:`eigen_profile`); a scene's ``noise`` adds the
    random series times ``noise t f(r)``.  The Cartesian gradient and Hessian come from the
    polar ones (:func:`polar_to_cartesian`).

    Returns
    -------
    callable or None
        ``w0(p) -> (value (n,), grad (2, n), hess (2, 2, n))``; None for a flat reference.
    """
    amplitude = scene.amplitude * scene.t
    kind = scene.imperfection.split()[0]
    cone = _cone_profile(scene.w)
    terms = []  # (amplitude, profile, wavenumbers, weights, phases)
    if kind != "none" and amplitude != 0.0:
        if kind == "eigen":
            m, profile = eigen_profile(scene)
            terms.append((amplitude, profile, np.array([m]), np.array([1.0]), np.zeros(1)))
        elif kind == "mode":
            terms.append((amplitude, cone, np.array([scene.imposed_mode]), np.array([1.0]),
                          np.zeros(1)))
        else:
            terms.append((amplitude, cone, *_random_series(scene)))
    if scene.noise:
        terms.append((scene.noise * scene.t, cone, *_random_series(scene)))
    if not terms:
        return None

    def w0(p: np.ndarray):
        r, theta = np.hypot(p[0], p[1]), np.arctan2(p[1], p[0])
        polar = np.zeros((6, r.size))  # g, g_r, g_t, g_rr, g_rt, g_tt
        for a, profile, ks, weights, phases in terms:
            phase = np.outer(ks, theta) + phases[:, None]
            S = weights @ np.cos(phase)
            S_t = -(weights * ks) @ np.sin(phase)
            S_tt = -(weights * ks**2) @ np.cos(phase)
            f, f_r, f_rr = profile(r)
            polar += a * np.array([f * S, f_r * S, f * S_t, f_rr * S, f_r * S_t, f * S_tt])
        return polar_to_cartesian(r, theta, *polar)

    return w0


def _cone_profile(w: float):
    """``f = (1 + (r - 1)/w)/2`` with ``f_r``, ``f_rr``: the profile of ``mode`` and ``random``."""
    def profile(r):
        return 0.5 * (1.0 + (r - 1.0) / w), 0.5 / w + 0.0 * r, 0.0 * r
    return profile


def _random_series(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wavenumbers, normalised weights and phases of the ``random`` series (the draws of
    :func:`annulus.scenes.imperfections.imperfection_field`, in the same order)."""
    ks, weights, phases = random_series(scene)
    return ks, weights / np.sum(np.abs(weights)), phases


def eigen_profile(scene: Scene):
    """Wavenumber ``m`` and smooth radial profile ``F`` of the scene's FvK buckling mode.

    The Bloch mode on the strip (:func:`annulus.scenes.imperfections.eigenmode`) is
    phased so that its values on the cut ``theta = 0`` are real: they are ``F(r_i)`` at the
    mesh radii, scaled as FvK's field (largest vertex value of the full annulus 1, a crest
    on ``theta = 0``).  ``F`` is the cubic spline through them (not-a-knot; a parabola on
    ``n_r = 2``), so ``w0 = A t F(r) cos(m theta)`` matches FvK's eigen field at the cut
    vertices exactly and elsewhere to the separability of the discrete mode (the alias
    ``n_theta / 2 - m`` of the two-column strip; measured in docs/exact.md).

    Returns
    -------
    m : int
    profile : callable
        ``profile(r) -> (F, F_r, F_rr)``.
    """
    mode = eigenmode(scene)
    radii = 1.0 + scene.w * graded(scene.n_r, scene.grading, "low")  # the mesh's rings
    values = vertex_values(mode)[:, 0]  # column theta = 0 of the full annulus
    spline = CubicSpline(radii, values)
    derivative, second = spline.derivative(1), spline.derivative(2)

    def profile(r):
        return spline(r), derivative(r), second(r)

    return mode.m, profile


def polar_to_cartesian(r, theta, g, g_r, g_t, g_rr, g_rt, g_tt):
    """Value, Cartesian gradient ``(2, n)`` and Hessian ``(2, 2, n)`` from polar derivatives.

    ``grad g = g_r e_r + g_t / r e_theta``; the Hessian in the polar frame is
    ``[[g_rr, g_rt/r - g_t/r^2], [., g_tt/r^2 + g_r/r]]``, rotated by ``[e_r e_theta]``.
    """
    c, s = np.cos(theta), np.sin(theta)
    frame = np.array([[c, -s], [s, c]])  # columns e_r, e_theta
    polar_grad = np.array([g_r, g_t / r])
    h_rt = g_rt / r - g_t / r**2
    polar_hess = np.array([[g_rr, h_rt], [h_rt, g_tt / r**2 + g_r / r]])
    grad = np.einsum("abn,bn->an", frame, polar_grad)
    hess = np.einsum("acn,cdn,bdn->abn", frame, polar_hess, frame)
    return g, grad, hess


def draw_rim_onto_cylinder(constraints: Constraints, space: ExactSpace, nodes: np.ndarray,
                           delta: float) -> dict[int, tuple[np.ndarray, np.ndarray, float]]:
    """In-plane rim conditions of ``u = -delta e_r`` at the rim vertices ``nodes``.

    Values ``u_x, u_y = -delta (cos theta, sin theta)`` are fixed and the derivative along
    the rim ``e_theta . grad u = delta (sin theta, -cos theta)`` imposed by one tie per
    component (:func:`annulus.scenes.rims.tie_direction`, on the stored DOFs, which
    hold ``h`` times the gradient, :attr:`ExactSpace.scale`).

    Returns
    -------
    dict
        Every constrained DOF with its definition ``(masters, coefficients, offset)`` (a
        fixed DOF has no masters), for :func:`substitute`.
    """
    basis = space.basis
    theta = np.arctan2(space.mesh.p[1, nodes], space.mesh.p[0, nodes])
    c, s = np.cos(theta), np.sin(theta)
    defined = {}
    for component, value, along in (("x", -delta * c, delta * s), ("y", -delta * s, -delta * c)):
        dofs = space.dofs(component, basis.nodal_dofs[VALUE, nodes])
        constraints.fix(dofs, value)
        defined.update({int(d): (np.empty(0, dtype=np.int64), np.empty(0), float(v))
                        for d, v in zip(dofs, value, strict=True)})
        gx = space.dofs(component, basis.nodal_dofs[GRADIENT[0], nodes])
        gy = space.dofs(component, basis.nodal_dofs[GRADIENT[1], nodes])
        for i in range(nodes.size):
            a, b, v = -s[i], c[i], along[i] / space.scale[gx[i] % space.n]
            slave = tie_direction(constraints, int(gx[i]), int(gy[i]), a, b, v)
            # the tie tie_direction made: the DOF of larger |coefficient| in terms of the other
            master, own, other = (gy[i], a, b) if slave == gx[i] else (gx[i], b, a)
            defined[slave] = (np.array([master]), np.array([-other / own]), v / own)
    return defined


def slide_rim_on_cylinder(constraints: Constraints, space: ExactSpace, nodes: np.ndarray,
                          delta: float) -> dict[int, tuple[np.ndarray, np.ndarray, float]]:
    """``rim = "slip"``: ``u . e_r = -delta`` along the rim, in the rim vertices' DOFs.

    FvK's :func:`annulus.scenes.rims.slide_on_cylinder` in Argyris DOFs: at every rim
    vertex the value tie ``u . e_r = -delta`` (:func:`tie_direction`), and its derivative
    along the rim, ``e_r . (grad u) e_theta + u . e_theta = 0`` (``d e_r / d theta =
    e_theta`` on the unit circle), as one tie of the gradient DOF of largest coefficient on
    the other three and the two values.  The vertex nearest ``theta = 0`` is pinned as in
    :func:`draw_rim_onto_cylinder` (value and derivative along the rim), the gauge of the
    rigid rotation.  The condition is FvK's, affine in ``u``: a rim point slid by ``s``
    along the rim sits ``s^2 / (2 (1 - delta))`` outside the cylinder (the constraints are
    affine; docs/exact.md reports the size).

    Returns
    -------
    dict
        The constrained DOFs with their definitions, as :func:`draw_rim_onto_cylinder`.
    """
    basis = space.basis
    theta = np.arctan2(space.mesh.p[1, nodes], space.mesh.p[0, nodes])
    pinned = int(np.argmin(np.abs(theta)))
    defined = draw_rim_onto_cylinder(constraints, space, nodes[pinned:pinned + 1], delta)
    for i in np.delete(np.arange(nodes.size), pinned):
        c, s = np.cos(theta[i]), np.sin(theta[i])
        ux, uy = (int(space.dofs(k, [basis.nodal_dofs[VALUE, nodes[i]]])[0]) for k in "xy")
        slave = tie_direction(constraints, ux, uy, c, s, -delta)
        master, own, other = (uy, c, s) if slave == ux else (ux, s, c)
        defined[slave] = (np.array([master]), np.array([-other / own]), -delta / own)
        # e_r . (grad u) e_theta + u . e_theta = 0 on stored DOFs (gradient = scale^-1 x)
        gradient = np.array([space.dofs(k, basis.nodal_dofs[list(GRADIENT), nodes[i]])
                             for k in "xy"]).ravel()  # u_x,x  u_x,y  u_y,x  u_y,y
        h = 1.0 / space.scale[gradient[0] % space.n]
        weights = np.array([-c * s, c * c, -s * s, s * c]) / h
        j = int(np.argmax(np.abs(weights)))
        terms = {int(g): -w / weights[j] for k, (g, w) in enumerate(zip(gradient, weights,
                 strict=True)) if k != j}
        # the values' part, u . e_theta = -s u_x + c u_y, with the tied value substituted
        offset = 0.0
        for dof, w in ((ux, -s), (uy, c)):
            if dof == slave:
                offset += -w * defined[slave][2] / weights[j]
                terms[master] = terms.get(master, 0.0) - w * defined[slave][1][0] / weights[j]
            else:
                terms[dof] = terms.get(dof, 0.0) - w / weights[j]
        masters = np.array(list(terms))
        coefficients = np.array(list(terms.values()))
        constraints.tie(int(gradient[j]), masters, coefficients, offset)
        defined[int(gradient[j])] = (masters, coefficients, offset)
    return defined


def clamp_rim_deflection(constraints: Constraints, space: ExactSpace, nodes: np.ndarray,
                         facets: np.ndarray, reference: np.ndarray) -> dict:
    """Hold ``u_z`` at the ``reference`` state on the rim: value and gradient at the rim
    vertices ``nodes``, normal derivative at the rim ``facets``; returns the fixed DOFs."""
    basis = space.basis
    local = np.concatenate([basis.nodal_dofs[[VALUE, *GRADIENT]][:, nodes].ravel(),
                            basis.facet_dofs[0, facets]])
    dofs = space.dofs("z", local)
    constraints.fix(dofs, reference[dofs])
    return {int(d): (np.empty(0, dtype=np.int64), np.empty(0), float(reference[d]))
            for d in dofs}


def hessian_rotation(c: float, s: float) -> np.ndarray:
    """``(H_xx, H_xy, H_yy)`` of ``R H R^T`` from those of ``H``, ``R = [[c, -s], [s, c]]``."""
    return np.array([[c * c, -2 * c * s, s * s],
                     [c * s, c * c - s * s, -c * s],
                     [s * s, 2 * c * s, c * c]])


def _pairs(first: np.ndarray, second: np.ndarray, points: np.ndarray) -> list[tuple[int, int]]:
    """``(master, slave)`` from the entities on the two cuts, matched by their radius."""
    radius = np.hypot(*points)
    pairs = []
    for slave in second:
        master = first[np.argmin(np.abs(radius[first] - radius[slave]))]
        if abs(radius[master] - radius[slave]) > 1e-9:
            raise ValueError(f"no image on the first cut at radius {radius[slave]}")
        pairs.append((int(master), int(slave)))
    return pairs


def cyclic_ties(space: ExactSpace, angle: float) -> list[Tie]:
    """Ties identifying the cut ``theta = angle`` of a sector with its cut ``theta = 0``.

    A cyclically symmetric displacement has ``v(R p) = R v(p)`` for its in-plane part
    ``v = (u_x, u_y)`` and ``u_z(R p) = u_z(p)``, ``R`` the rotation by ``angle``, hence

    - values: ``v' = R v``; gradients ``J_ia = dv_i/dx_a``: ``J' = R J R^T``; Hessians of
      each component: ``H' = R H R^T`` (:func:`hessian_rotation`), mixed by ``R``;
    - ``u_z``: value equal, gradient ``R grad``, Hessian ``R H R^T``;
    - edge normal derivatives on the cut facets: ``n' . J' = sigma R (n . J)`` and
      ``sigma`` times the master's for ``u_z``, where ``sigma = n' . (R n) = +-1`` compares
      the facets' own normals (:meth:`ExactSpace.facet_normals`, scikit-fem's orientation).

    The coefficients act on the stored DOFs: ``scale[master] / scale[slave]`` converts
    from scikit-fem's (:attr:`ExactSpace.scale`).

    Returns
    -------
    list of (slave, masters, coefficients)
    """
    mesh, basis = space.mesh, space.basis
    c, s = np.cos(angle), np.sin(angle)
    R = np.array([[c, -s], [s, c]])
    M = hessian_rotation(c, s)

    def on_cut(points, normal_angle):
        return np.flatnonzero(np.abs(-np.sin(normal_angle) * points[0]
                                     + np.cos(normal_angle) * points[1]) < 1e-10)

    midpoints = mesh.p[:, mesh.facets].mean(axis=1)
    nodes = _pairs(on_cut(mesh.p, 0.0), on_cut(mesh.p, angle), mesh.p)
    facets = _pairs(on_cut(midpoints, 0.0), on_cut(midpoints, angle), midpoints)
    normals = space.facet_normals()
    ties: list[Tie] = []

    def tie(slave_dofs, master_dofs, block):
        """slave_dofs[k] = sum_l block[k, l] master_dofs[l] (scikit-fem DOFs)."""
        for k, slave in enumerate(slave_dofs):
            coefficients = block[k] * space.scale[master_dofs % space.n] / space.scale[
                slave % space.n]
            keep = coefficients != 0.0
            ties.append((int(slave), master_dofs[keep], coefficients[keep]))

    plane = ("x", "y")
    for master, slave in nodes:
        rows = {"value": [VALUE], "gradient": list(GRADIENT), "hessian": list(HESSIAN)}
        blocks = {"value": np.eye(1), "gradient": R, "hessian": M}
        for name, rs in rows.items():
            local_m, local_s = basis.nodal_dofs[rs, master], basis.nodal_dofs[rs, slave]
            # in-plane: component mixing R (outer) times the tensor rotation of the DOF kind
            tie(np.concatenate([space.dofs(k, local_s) for k in plane]),
                np.concatenate([space.dofs(k, local_m) for k in plane]),
                np.kron(R, blocks[name]))
            tie(space.dofs("z", local_s), space.dofs("z", local_m), blocks[name])
    for master, slave in facets:
        sigma = float(np.sign(normals[:, slave] @ (R @ normals[:, master])))
        dm, ds = basis.facet_dofs[0, master], basis.facet_dofs[0, slave]
        tie(np.array([space.dofs(k, [ds])[0] for k in plane]),
            np.array([space.dofs(k, [dm])[0] for k in plane]), sigma * R)
        tie(space.dofs("z", [ds]), space.dofs("z", [dm]), np.array([[sigma]]))
    return ties


def substitute(constraints: Constraints, ties: list[Tie],
               defined: dict[int, tuple[np.ndarray, np.ndarray, float]]) -> None:
    """Add ``ties`` whose masters may themselves be constrained, by substitution.

    A cut vertex on the rim has its master DOFs fixed or tied by the rim conditions;
    :meth:`Constraints.build` wants ties of free DOFs, so each constrained master is
    replaced by its definition in ``defined``.  Slaves the rim conditions already
    determine directly are skipped (none are: the rim conditions skip the slave vertex).
    """
    for slave, masters, coefficients in ties:
        if slave in defined:
            continue
        terms: dict[int, float] = {}
        offset = 0.0
        for master, coefficient in zip(masters, coefficients, strict=True):
            if int(master) in defined:
                sub_masters, sub_coefficients, sub_offset = defined[int(master)]
                offset += coefficient * sub_offset
                for m, a in zip(sub_masters, sub_coefficients, strict=True):
                    terms[int(m)] = terms.get(int(m), 0.0) + coefficient * a
            else:
                terms[int(master)] = terms.get(int(master), 0.0) + coefficient
        if terms:
            constraints.tie(slave, np.array(list(terms)), np.array(list(terms.values())),
                            offset)
        else:
            constraints.fix(slave, offset)


class ExactInnerLame(InnerLame):
    """The inner-Lamé scene on :class:`~annulus.engine.exact.ExactProblem`.

    Shares the ring bookkeeping (:meth:`ring`, :meth:`full_ring`) and the path following
    (:meth:`follow`) of :class:`~annulus.scenes.inner_lame.InnerLame`; the spaces, the
    reference state and the rim and sector conditions are its own.

    Parameters
    ----------
    scene : Scene
        The inputs, with ``kinematics = "exact"``.

    Attributes
    ----------
    w0_field : callable or None
        The smooth stress-free deflection (:func:`smooth_imperfection`).
    rim_nodes : ndarray
        Mesh vertices on the inner rim, without the image vertex of a sector's second cut.
    rim_facets : ndarray
        Facets of the inner rim.
    """

    def __init__(self, scene: Scene) -> None:
        if scene.kinematics != "exact":
            raise ValueError("ExactInnerLame needs a scene with kinematics = 'exact'")
        self.scene = scene
        self.copies = 1 if scene.sector is None else scene.imposed_mode // scene.sector
        self.angle = 2 * np.pi / self.copies
        self.columns = scene.n_theta // self.copies
        self.mesh = annulus(scene.w, scene.n_r, self.columns, scene.grading,
                            sector=None if self.copies == 1 else self.angle)
        self.space = ExactSpace(self.mesh)
        self.radii = np.unique(np.round(np.hypot(*self.mesh.p), 12))
        self.w0_field = smooth_imperfection(scene)
        self.problem = ExactProblem(self.space, scene.material, w0=self.w0_field)
        self.ties = [] if self.copies == 1 else cyclic_ties(self.space, self.angle)
        on_rim = np.hypot(*self.mesh.p) < 1.0 + 1e-9
        slaves = {slave for slave, _, _ in self.ties}
        value = self.space.dofs("x", self.space.basis.nodal_dofs[VALUE])
        self.rim_nodes = np.array([n for n in np.flatnonzero(on_rim) if value[n] not in slaves],
                                  dtype=np.int64)
        self.rim_facets = self.mesh.facets_satisfying(lambda p: np.hypot(p[0], p[1]) < 1 + 1e-9)
        masters = {int(m) for _, ms, _ in self.ties for m in ms}
        # zero_mean eliminates the first DOF of the set, which must not be a tie's master.
        rim_z = self.space.dofs("z", self.space.basis.nodal_dofs[VALUE, self.rim_nodes])
        self.rim_z = np.array(sorted(rim_z.tolist(), key=lambda d: d in masters), dtype=np.int64)
        self._reference = self.space.interpolate(self._reference_field)

    def _reference_field(self, p: np.ndarray):
        n = p.shape[1]
        value, grad, hess = np.zeros((3, n)), np.zeros((3, 2, n)), np.zeros((3, 2, 2, n))
        if self.w0_field is not None:
            value[2], grad[2], hess[2] = self.w0_field(p)
        return value, grad, hess

    def reference_state(self) -> np.ndarray:
        """The stress-free start ``u = w0 e_z`` (exact nodal interpolation)."""
        return self._reference.copy()

    def reference_heights(self) -> np.ndarray:
        """``w0`` at the mesh vertices."""
        return self.space.split(self._reference)[2, self.space.basis.nodal_dofs[VALUE]]

    def constraint(self, delta: float) -> AffineConstraint:
        """Inner rim on the cylinder of radius ``1 - delta`` (scene ``rim``), sector ties."""
        constraints = Constraints(self.space.size)
        draw = slide_rim_on_cylinder if self.scene.rim == "slip" else draw_rim_onto_cylinder
        defined = draw(constraints, self.space, self.rim_nodes, delta)
        if self.scene.rim == "clamped":
            defined.update(clamp_rim_deflection(constraints, self.space, self.rim_nodes,
                                                self.rim_facets, self._reference))
        substitute(constraints, self.ties, defined)
        if self.scene.rim != "clamped":
            constraints.zero_mean(self.rim_z)
        return constraints.build()
