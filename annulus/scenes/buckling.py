"""Linear buckling of the flat inner-Lamé state, one azimuthal wavenumber at a time.

At ``w = 0`` the FvK tangent is block diagonal, ``[[K_membrane, 0], [0, K_bending + K_N]]``
with ``K_N = int (N grad dw) . grad z`` (``forms.stress_tangent``), and the flat state's
stress is linear in the contraction, ``N = Delta N_1``, where ``N_1`` is the membrane
(Lamé) solution at unit ``Delta``.  The flat state therefore loses stability at the
smallest ``Delta > 0`` of the buckling pencil

    K_bending phi = Delta (-K_1) phi,      K_1 = int (N_1 grad phi) . grad z.

The pencil commutes with rotations about the axis, so its modes separate by wavenumber
``m``.  A *Bloch strip* makes the separation exact on the discrete level: two element
columns of the annulus mesh (one period of its checkerboard, angle ``Theta = 4 pi /
n_theta``) with the complex condition ``phi(theta + Theta) = exp(i m Theta) phi(theta)``,
written in real arithmetic on a pair of copies ``phi = phi_c + i phi_s``.  Its modes are
exactly the modes of the full ``n_theta``-column mesh with wavenumber ``m`` (modulo
``n_theta / 2``), and the strip has a few hundred unknowns.

``K_bending`` is positive definite on a Bloch subspace with ``m >= 2`` (its kernel, the
affine deflections, has ``m = 0`` and ``m = 1`` only), so the largest ``mu = 1 / Delta`` of
``-K_1 phi = mu K_bending phi`` is found by ARPACK with ``K_bending`` factorized: the
shift-invert transformation of the buckling pencil about ``Delta = 0``.

``m = 1`` is special: the rigid tilt ``w = eps x`` is in the kernel of ``K_bending`` (the
rim conditions leave ``w`` free on the inner rim) while its geometric term
``eps^2 int N_1,xx dA = eps^2 / 2 int tr N_1 dA`` is negative, so ``Delta_c(1) = 0``
(:func:`tilt_curvature`, docs/wavenumber.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import asm

from ..engine import forms
from ..engine.constraints import Constraints
from ..engine.fvk import FvKProblem
from ..engine.linalg import factorize
from ..engine.material import Material
from ..engine.mesh import annulus, graded
from ..engine.space import FvKSpace
from .rims import draw_onto_cylinder
from .symmetry import cyclic_ties


def lame_closed_form(r: np.ndarray, w: float, nu: float, modulus: float) -> dict[str, np.ndarray]:
    """Plane-stress Lamé field of the annulus ``1 <= r <= R = 1 + w`` at unit contraction.

    ``u_r = a r + b / r`` solves the axisymmetric membrane equilibrium; ``u_r(1) = -1``
    and a free outer rim, ``N_rr(R) = Y' [(1 + nu) a - (1 - nu) b / R^2] = 0``, give

        b = -1 / (1 + (1 - nu) / ((1 + nu) R^2)),   a = (1 - nu) b / ((1 + nu) R^2),
        N_rr = Y' [(1 + nu) a - (1 - nu) b / r^2] = (1 - nu) Y' b (1/R^2 - 1/r^2) >= 0,
        N_tt = Y' [(1 + nu) a + (1 - nu) b / r^2] < 0,
        N_rr + N_tt = 2 (1 + nu) Y' a < 0 (uniform),

    with ``Y' = modulus = Y / (1 - nu^2)``: radial tension, hoop compression.

    Returns
    -------
    dict
        ``u_r``, ``N_rr``, ``N_tt`` at ``r`` and the constants ``a``, ``b``.
    """
    R2 = (1.0 + w) ** 2
    b = -1.0 / (1.0 + (1.0 - nu) / ((1.0 + nu) * R2))
    a = (1.0 - nu) * b / ((1.0 + nu) * R2)
    r = np.asarray(r, dtype=float)
    return {
        "u_r": a * r + b / r,
        "N_rr": modulus * ((1.0 + nu) * a - (1.0 - nu) * b / r**2),
        "N_tt": modulus * ((1.0 + nu) * a + (1.0 - nu) * b / r**2),
        "a": a,
        "b": b,
    }


def tilt_curvature(w: float, material: Material) -> float:
    """Closed-form ``int N_1,xx dA``: the second variation per ``eps^2`` of the tilt ``eps x``.

    ``int N_xx dA = 1/2 int (N_rr + N_tt) dA = (1 + nu) Y' a pi (R^2 - 1)`` (J per unit
    contraction), negative for every width: the tilt lowers the energy at any ``Delta > 0``.
    """
    modulus = material.Y / (1.0 - material.nu**2)
    a = lame_closed_form(1.0, w, material.nu, modulus)["a"]
    return float((1.0 + material.nu) * modulus * a * np.pi * ((1.0 + w) ** 2 - 1.0))


@dataclass
class Strip:
    """Two element columns of the annulus mesh with the Lamé prestress at unit contraction.

    Attributes
    ----------
    space : FvKSpace
        Spaces on the strip ``0 <= theta <= angle``.
    angle : float
        Opening angle ``Theta = 4 pi / n_theta``.
    membrane : ndarray
        State ``[u, 0]`` of the flat state at ``Delta = 1``.
    K_bending, K_stress : scipy.sparse.csr_matrix
        ``int C_B grad grad phi : grad grad z`` and ``int (N_1 grad phi) . grad z``.
    ties : list
        Cyclic ties of the bending DOFs ``(slave, master, sign)``, in bending-DOF numbering.
    w, n_r, n_theta, grading : float, int, int, float
        The annulus mesh the strip is cut from.
    """

    space: FvKSpace
    angle: float
    membrane: np.ndarray
    K_bending: sp.csr_matrix
    K_stress: sp.csr_matrix
    ties: list[tuple[int, int, float]]
    w: float
    n_r: int
    n_theta: int
    grading: float


def strip(w: float, material: Material, n_r: int, n_theta: int, grading: float = 0.0,
          membrane_order: int = 3) -> Strip:
    """The Bloch strip of the ``n_r x n_theta`` annulus mesh (``n_theta`` even).

    The prestress is computed on the strip itself: the inner rim drawn in by ``Delta = 1``
    and the cuts identified by the rotated periodic ties, which admit the axisymmetric
    Lamé state exactly as the full annulus does.

    Parameters
    ----------
    w : float
        Annulus width (inner radius 1).
    material : Material
        Moduli and thickness.
    n_r, n_theta : int
        Rows across the width and columns around the full annulus (even).
    grading : float
        Radial grading toward the inner rim, as in :func:`annulus.engine.mesh.annulus`.
    membrane_order : int
        Lagrange order of the membrane.

    Raises
    ------
    ValueError
        If ``n_theta`` is odd or below 4.
    """
    if n_theta < 4 or n_theta % 2:
        raise ValueError(f"the Bloch strip needs an even n_theta >= 4, got {n_theta}")
    angle = 4.0 * np.pi / n_theta
    space = FvKSpace(annulus(w, n_r, 2, grading, sector=angle), membrane_order)
    problem = FvKProblem(space, material)
    ub = space.membrane_basis
    inner = space.mesh.facets_satisfying(lambda p: np.hypot(p[0], p[1]) < 1.0 + 1e-9)
    constraints = Constraints(space.size)
    fixed = draw_onto_cylinder(constraints, ub,
                               {c: ub.get_dofs(inner).all(f"u^{c + 1}") for c in range(2)}, 1.0)
    ties = cyclic_ties(space, angle)
    for slave, masters, coefficients in ties:
        if slave < space.n_u and slave not in fixed:
            constraints.tie(slave, masters, coefficients)
    constraint = constraints.build()
    x = constraint.g.copy()
    columns, eta = problem.relax(x, constraint)
    dy = np.zeros(constraint.T.shape[1])
    dy[columns] = eta
    x = x + constraint.T @ dy
    N = problem.fields(x).N
    K_stress = asm(forms.stress_tangent, space.bending_basis, N=N).tocsr()
    w_ties = [(slave - space.n_u, int(masters[0]) - space.n_u, float(coefficients[0]))
              for slave, masters, coefficients in ties if slave >= space.n_u]
    return Strip(space, angle, x, problem.K_bending, K_stress, w_ties, w, n_r, n_theta, grading)


def bloch_constraint(strip: Strip, m: int) -> sp.csr_matrix:
    """``T`` of ``[phi_c, phi_s] = T y`` with ``phi(theta + Theta) = exp(i m Theta) phi(theta)``."""
    n = strip.space.n_w
    c, s = np.cos(m * strip.angle), np.sin(m * strip.angle)
    constraints = Constraints(2 * n)
    for slave, master, sign in strip.ties:
        masters = np.array([master, master + n])
        constraints.tie(slave, masters, sign * np.array([c, -s]))
        constraints.tie(slave + n, masters, sign * np.array([s, c]))
    return constraints.build().T


@dataclass
class BucklingMode:
    """Critical contraction and mode of one wavenumber.

    Attributes
    ----------
    m : int
        Wavenumber.
    delta_c : float
        Smallest positive ``Delta`` at which the flat state of this wavenumber is neutral.
    higher : ndarray
        The next critical contractions of the same wavenumber (radial overtones), ascending.
    strip : Strip
        Where the mode lives.
    phi : ndarray, complex
        Bending DOFs of ``phi_c + i phi_s`` on the strip, phased so that the largest
        nodal value on the cut ``theta = 0`` is real and positive, and scaled to a largest
        nodal modulus of 1.
    """

    m: int
    delta_c: float
    higher: np.ndarray
    strip: Strip
    phi: np.ndarray


def buckling_mode(strip: Strip, m: int, count: int = 3) -> BucklingMode:
    """The ``count`` lowest critical contractions of wavenumber ``m >= 2`` on ``strip``.

    Parameters
    ----------
    strip : Strip
        The Bloch strip (:func:`strip`).
    m : int
        Wavenumber.
    count : int
        How many distinct critical contractions to look for (the first is ``delta_c``, the
        rest ``higher``; ARPACK may return fewer).

    Raises
    ------
    ValueError
        If ``m < 2`` (``m = 1`` is the tilt, :func:`tilt_curvature`), if ``m`` is aliased
        on the strip's mesh (``m >= n_theta / 4``), or if no mode buckles under contraction.
    """
    period = round(2 * np.pi / strip.angle)
    if m < 2 or 2 * m >= period:
        raise ValueError(f"wavenumber m must satisfy 2 <= m < n_theta / 4 = {period / 2:g}, "
                         f"got {m}")
    T = bloch_constraint(strip, m)
    A = (T.T @ sp.block_diag([-strip.K_stress, -strip.K_stress]) @ T).tocsc()
    M = (T.T @ sp.block_diag([strip.K_bending, strip.K_bending]) @ T).tocsc()
    factor = factorize(M)
    if factor is None or factor.negative_pivots:
        raise ValueError(f"bending stiffness is not positive definite for m = {m}")
    n = A.shape[0]
    k = min(2 * count, n - 1)
    inverse = spla.LinearOperator((n, n), matvec=factor.solve, dtype=float)
    mu, vectors = spla.eigsh(A, k=k, M=M, Minv=inverse, which="LA",
                             v0=np.random.default_rng(0).standard_normal(n))
    order = np.argsort(mu)[::-1]
    mu, vectors = mu[order], vectors[:, order]
    if mu[0] <= 0.0:
        raise ValueError(f"no mode of wavenumber {m} buckles under contraction")
    deltas = _distinct(1.0 / mu[mu > 0.0])
    x = T @ vectors[:, 0]
    nw = strip.space.n_w
    phi = x[:nw] + 1j * x[nw:]
    return BucklingMode(m, float(deltas[0]), deltas[1:], strip, _phased(strip, phi))


def _distinct(values: np.ndarray, rtol: float = 1e-6) -> np.ndarray:
    """Ascending ``values`` with near-equal neighbours merged.

    Each Bloch eigenvalue is double (``phi`` and ``i phi``); ARPACK may return one or both.
    """
    values = np.sort(values)
    keep = np.concatenate([[True], np.diff(values) > rtol * values[1:]])
    return values[keep]


def _phased(strip: Strip, phi: np.ndarray) -> np.ndarray:
    # The phase puts a crest (like cos(m theta)) on theta = 0 at the largest cut value.
    nodal = strip.space.bending_basis.nodal_dofs[0]
    on_cut = nodal[np.abs(strip.space.mesh.p[1]) < 1e-10]
    ref = phi[on_cut[np.argmax(np.abs(phi[on_cut]))]]
    return phi * np.conj(ref) / np.abs(ref) ** 2


def vertex_values(mode: BucklingMode) -> np.ndarray:
    """The mode's deflection at the vertices of the full annulus mesh, shape ``(n_r + 1, n_theta)``.

    Column ``c = 2 j + l`` of the full ``n_r x n_theta`` mesh is column ``l`` of the strip's
    ``j``-th copy, whose values are ``Re(exp(i j m Theta) phi)``.  Scaled to a largest
    absolute value of 1, a crest at ``theta = 0``.
    """
    values = _unscaled_vertex_values(mode)
    return values / np.max(np.abs(values))


def _unscaled_vertex_values(mode: BucklingMode) -> np.ndarray:
    s = mode.strip
    copy, local = np.divmod(np.arange(s.n_theta), 2)
    strip_node = np.arange(s.n_r + 1)[:, None] * 3 + local[None, :]
    phi = mode.phi[s.space.bending_basis.nodal_dofs[0][strip_node]]
    return np.real(np.exp(1j * mode.m * s.angle * copy) * phi)


def display_mesh(mode: BucklingMode, max_rings: int = 40, per_wavelength: int = 12
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A lighter full-annulus triangulation of the mode for viewing (e.g. ParaView).

    Every ring up to ``max_rings`` rings (inner and outer rim always kept) and about
    ``per_wavelength`` columns per wavelength (at least 96 around, as the mesh allows) of
    the mesh's vertices, with the seam ``theta = 2 pi`` duplicated.

    Returns
    -------
    points : ndarray, shape (3, n)
        ``(x, y, 0)``.
    triangles : ndarray, shape (3, n_triangles)
    w : ndarray, shape (n,)
        :func:`vertex_values` at the points.
    """
    s = mode.strip
    values = vertex_values(mode)
    rings = np.unique(np.linspace(0, s.n_r, min(s.n_r, max_rings) + 1).round().astype(int))
    step = max(1, s.n_theta // max(per_wavelength * mode.m, 96))
    columns = np.arange(0, s.n_theta + 1, step)
    if columns[-1] != s.n_theta:
        columns = np.append(columns, s.n_theta)
    radii = 1.0 + s.w * graded(s.n_r, s.grading, "low")[rings]
    theta = 2 * np.pi * columns / s.n_theta
    R, TH = np.meshgrid(radii, theta, indexing="ij")
    points = np.vstack([(R * np.cos(TH)).ravel(), (R * np.sin(TH)).ravel(), 0.0 * R.ravel()])
    nc = columns.size
    i, k = np.meshgrid(np.arange(rings.size - 1), np.arange(nc - 1), indexing="ij")
    n00, n01 = (i * nc + k).ravel(), (i * nc + k + 1).ravel()
    n10, n11 = n00 + nc, n01 + nc
    triangles = np.hstack([np.vstack([n00, n01, n11]), np.vstack([n00, n11, n10])])
    return points, triangles, values[rings][:, columns % s.n_theta].ravel()


def field(mode: BucklingMode, p: np.ndarray) -> np.ndarray:
    """The mode's deflection ``Re phi`` at points ``p`` (2, ...) of the full annulus.

    Scaled like :func:`nodal_field` (largest vertex value 1).  Points must lie inside the
    annulus (quadrature points do); a point on a strip cut may fall outside by round-off.
    """
    s = mode.strip
    shape = p.shape[1:]
    x = p.reshape(2, -1)
    theta = np.mod(np.arctan2(x[1], x[0]), 2 * np.pi)
    copy = np.minimum(np.floor(theta / s.angle), round(2 * np.pi / s.angle) - 1)
    c, sn = np.cos(copy * s.angle), np.sin(copy * s.angle)
    local = np.vstack([c * x[0] + sn * x[1], -sn * x[0] + c * x[1]])
    values = np.real(np.exp(1j * mode.m * s.angle * copy)
                     * (s.space.bending_basis.probes(local) @ mode.phi))
    return (values / np.max(np.abs(_unscaled_vertex_values(mode)))).reshape(shape)


def curve(w: float, material: Material, modes: range, n_r: int = 2,
          elements_per_wavelength: int = 24, grading: float = 0.0,
          membrane_order: int = 3) -> list[BucklingMode]:
    """``Delta_c(m)`` for every ``m`` in ``modes``, each on a mesh sized by its wavelength.

    Mode ``m`` uses ``n_theta = elements_per_wavelength * m`` columns and
    ``max(n_r, ceil(elements_per_wavelength * m * w / (2 pi)))`` rows, so elements are about
    square at the inner rim and the discretization error is the same fraction for every
    ``m`` (about 0.3 % at 24, docs/wavenumber.md).
    """
    if elements_per_wavelength < 6 or elements_per_wavelength % 2:
        raise ValueError(f"elements_per_wavelength must be even and >= 6, "
                         f"got {elements_per_wavelength}")
    out = []
    for m in modes:
        rows = max(n_r, int(np.ceil(elements_per_wavelength * m * w / (2 * np.pi))))
        out.append(buckling_mode(
            strip(w, material, rows, elements_per_wavelength * m, grading, membrane_order), m))
    return out


@dataclass
class Tilt:
    """The rigid tilt ``w = eps x`` (``m = 1``) measured on a strip, per ``eps^2`` and unit Delta.

    Attributes
    ----------
    bending : float
        ``x^T K_bending x`` over the full annulus (J); zero up to round-off.
    geometric : float
        ``x^T K_1 x = int N_1,xx dA`` over the full annulus (J per unit contraction).
    closed_form : float
        :func:`tilt_curvature`.
    """

    bending: float
    geometric: float
    closed_form: float

    @property
    def delta_c(self) -> float:
        """Critical contraction of the tilt: 0 when it costs no bending and ``geometric < 0``."""
        return 0.0 if self.geometric < 0.0 else float("inf")


def tilt(strip: Strip, material: Material) -> Tilt:
    """Bending and geometric terms of the tilt on ``strip``, summed over the full annulus.

    ``x + i y = r exp(i theta)`` is the Bloch-periodic form of the tilt with ``m = 1``; both
    components are linear, hence exact in the Morley space.  By rotational symmetry
    ``int N_xx = int N_yy = 1/2 int tr N``, so the strip's ``x^T K x + y^T K y`` times the
    ``n_theta / 2`` copies is twice the full annulus' tilt term.
    """
    space = strip.space
    x, y = space.project_w(lambda p: p[0]), space.project_w(lambda p: p[1])
    copies = strip.n_theta / 2

    def both(K):
        return float(0.5 * copies * (x @ (K @ x) + y @ (K @ y)))

    return Tilt(both(strip.K_bending), both(strip.K_stress), tilt_curvature(strip.w, material))
