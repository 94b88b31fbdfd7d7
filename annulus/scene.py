"""The inner-Lamé scene: annulus, imperfection, boundary conditions, measurement rings.

Inner rim (r = 1): u_r = -Delta and u_theta = 0 at every membrane DOF, w free; the
rigid vertical translation is removed by requiring the mean of the nodal
deflections on the inner rim to vanish (``Constraints.zero_mean``), which pins no
point and does not bias the shape.  Outer rim (r = 1 + w): free.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np
from skfem import BilinearForm, LinearForm, asm

from .constraints import AffineConstraint, Constraints
from .continuation import PathOptions, PathState, Step, follow
from .linalg import factorize
from .material import Material
from .mesh import annulus
from .problem import FvKProblem
from .solver import NewtonOptions
from .space import FvKSpace

#: Fewest elements per wavelength 2 pi / m along the inner rim a scene accepts.
MIN_ELEMENTS_PER_WAVELENGTH = 6
#: Elements per wavelength (and per unit width) at which the outer-region energy of the
#: representative sample (w = 1, t = 6.67e-4, m = 25) is within 1 % of a 48-element
#: reference at Delta = 0.2 (``annulus bench``, docs/performance.md).
ONE_PERCENT_RESOLUTION = 24


@dataclass(frozen=True)
class Scene:
    """Every input of an inner-Lamé run (SI units, lengths in inner radii).

    Parameters
    ----------
    w, t, E, nu : float
        Width, thickness, Young's modulus and Poisson ratio.
    delta_max : float
        Final contraction of the inner rim (paper: 0.267).
    imperfection : str
        ``"mode M"``, ``"random"`` or ``"none"``.
    amplitude : float
        Imperfection amplitude in units of ``t``.
    seed : int
        Seed of the ``random`` imperfection.
    mode_band : tuple of int
        Azimuthal modes ``[m_lo, m_hi]`` of the ``random`` imperfection.
    spectral_slope : float
        Mode weights of ``random`` scale as ``k**-spectral_slope``.
    n_r, n_theta : int
        Element rows across the width and columns around the circle.
    grading : float
        Radial grading toward the inner rim, in [0, 1).
    membrane_order : int
        Lagrange order of the membrane (3: no membrane locking, docs/theory.md).
    first_step, max_step : float
        First and largest contraction increment.
    elements_per_wavelength : int, optional
        With a ``mode M`` imperfection, set the mesh from the wavelength instead of
        ``n_r``/``n_theta``: ``n_theta = N M`` and ``n_r = max(2, round(N w))``.
        :data:`ONE_PERCENT_RESOLUTION` reaches 1 % on the outer-region energy of the
        representative sample (docs/performance.md).
    sector : int, optional
        Simulate ``sector`` wavelengths of a ``mode M`` scene with cyclic symmetry
        (``M`` must be a multiple of it, and ``n_theta`` of ``M / sector``); energies
        are reported for the full annulus.
    """

    w: float = 1.0
    t: float = 2.67e-3
    E: float = 0.907125e6
    nu: float = 0.475
    delta_max: float = 0.267
    imperfection: str = "mode 12"
    amplitude: float = 5.0
    seed: int = 0
    mode_band: tuple[int, int] = (2, 40)
    spectral_slope: float = 0.0
    n_r: int = 10
    n_theta: int = 192
    grading: float = 0.0
    membrane_order: int = 3
    first_step: float = 1e-4
    max_step: float = 0.02
    elements_per_wavelength: int | None = None
    sector: int | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{f.name} must be finite, got {value}")
        Material(self.E, self.nu, self.t)
        if self.w <= 0:
            raise ValueError(f"w (width) must be > 0, got {self.w}")
        if self.t >= self.w:
            raise ValueError(f"t (thickness) must be < w = {self.w}, got {self.t}")
        if not 0 < self.delta_max < 1:
            raise ValueError(f"delta_max must lie in (0, 1), got {self.delta_max}")
        if self.n_r < 2 or self.n_theta < 8:
            raise ValueError(f"mesh needs n_r >= 2 and n_theta >= 8, got {self.n_r}x{self.n_theta}")
        if self.amplitude < 0:
            raise ValueError(f"amplitude must be >= 0 (units of t), got {self.amplitude}")
        if not 0 < self.first_step <= self.max_step:
            raise ValueError("need 0 < first_step <= max_step")
        lo, hi = self.mode_band
        if not 2 <= lo <= hi:
            raise ValueError(f"mode_band must satisfy 2 <= m_lo <= m_hi, got {self.mode_band}")
        mode = self.imposed_mode
        if self.elements_per_wavelength is not None:
            if mode is None or self.elements_per_wavelength < MIN_ELEMENTS_PER_WAVELENGTH:
                raise ValueError(
                    "elements_per_wavelength needs a 'mode M' imperfection and a value >= "
                    f"{MIN_ELEMENTS_PER_WAVELENGTH}, got {self.elements_per_wavelength}"
                )
            n = self.elements_per_wavelength
            object.__setattr__(self, "n_theta", n * mode)
            object.__setattr__(self, "n_r", max(2, round(n * self.w)))
        if self.sector is not None:
            if mode is None:
                raise ValueError("sector needs a 'mode M' imperfection: the symmetry is 2 pi / M")
            if self.sector < 1 or mode % self.sector or self.n_theta % (mode // self.sector):
                raise ValueError(
                    f"sector = {self.sector} must divide the mode {mode}, and mode/sector = "
                    f"{mode / self.sector:g} must divide n_theta = {self.n_theta}"
                )
        if mode is not None and self.n_theta / mode < MIN_ELEMENTS_PER_WAVELENGTH:
            raise ValueError(
                f"n_theta = {self.n_theta} gives {self.n_theta / mode:.1f} elements per "
                f"wavelength of mode {mode}; at least {MIN_ELEMENTS_PER_WAVELENGTH} are needed"
            )

    @property
    def imposed_mode(self) -> int | None:
        """The mode of a ``"mode M"`` imperfection, else None."""
        kind, *rest = self.imperfection.split()
        if kind == "mode":
            if len(rest) != 1 or not rest[0].isdigit() or int(rest[0]) < 2:
                raise ValueError(f"imperfection 'mode M' needs an integer M >= 2, got {rest}")
            return int(rest[0])
        if kind not in ("random", "none") or rest:
            raise ValueError(
                f"imperfection must be 'mode M', 'random' or 'none', got {self.imperfection!r}"
            )
        return None

    @property
    def material(self) -> Material:
        """The scene's :class:`Material`."""
        return Material(self.E, self.nu, self.t)

    def to_dict(self) -> dict:
        """All inputs with defaults filled in (JSON-serializable)."""
        d = asdict(self)
        d["mode_band"] = list(self.mode_band)
        return d


def default_scene_table() -> dict:
    """The packaged ``default.toml`` as a dict."""
    text = resources.files("annulus").joinpath("default.toml").read_text()
    return tomllib.loads(text)


def load_scene(path: str | Path | None = None, overrides: dict | None = None) -> Scene:
    """Build a :class:`Scene` from the defaults, a TOML file and command-line overrides.

    Raises
    ------
    ValueError
        Unknown keys, a missing or malformed file, or out-of-range values.
    """
    table = default_scene_table()
    if path is not None:
        try:
            table.update(tomllib.loads(Path(path).read_text()))
        except FileNotFoundError:
            raise ValueError(f"scene file {path} does not exist") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"scene file {path} is not valid TOML: {err}") from None
    table.update({k: v for k, v in (overrides or {}).items() if v is not None})
    known = {f.name for f in fields(Scene)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ValueError(f"unknown scene keys {unknown}; known keys are {sorted(known)}")
    return Scene(**{key: _typed(key, value) for key, value in table.items()})


def _typed(key: str, value):
    """``value`` checked against the type of the Scene field ``key`` (ints are valid floats)."""
    default = {f.name: f.default for f in fields(Scene)}[key]
    if key == "sector" and value is None:
        return None
    expected = type(default) if default is not None else int
    if expected is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if expected is tuple:
        if (isinstance(value, list | tuple) and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
            return tuple(value)
        raise ValueError(f"{key} must be a pair of integers [m_lo, m_hi], got {value!r}")
    if isinstance(value, expected) and not isinstance(value, bool):
        return value
    raise ValueError(f"{key} must be of type {expected.__name__}, got {value!r}")


class InnerLame:
    """The discretized scene: mesh, spaces, FvK problem and the boundary conditions at Delta.

    With ``scene.sector = k`` only the sector ``0 <= theta <= Theta = 2 pi k / m`` is
    meshed and its two cuts are identified (cyclic symmetry): every DOF on the cut
    ``theta = Theta`` is tied to its image on ``theta = 0``.  Deflections and Morley
    normal slopes are equal there (up to the sign of the global edge orientation); the
    in-plane displacements are rotated, ``u(Theta) = R(Theta) u(0)``.

    Parameters
    ----------
    scene : Scene
        The inputs.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.copies = 1 if scene.sector is None else scene.imposed_mode // scene.sector
        self.angle = 2 * np.pi / self.copies
        self.columns = scene.n_theta // self.copies
        self.mesh = annulus(scene.w, scene.n_r, self.columns, scene.grading,
                            sector=None if self.copies == 1 else self.angle)
        self.space = FvKSpace(self.mesh, scene.membrane_order)
        self.radii = np.unique(np.round(np.hypot(*self.mesh.p), 12))
        ub, wb = self.space.membrane_basis, self.space.bending_basis
        inner = self.mesh.facets_satisfying(lambda p: np.hypot(p[0], p[1]) < 1.0 + 1e-9)
        self._inner_u = {c: ub.get_dofs(inner).all(f"u^{c + 1}") for c in range(2)}
        inner_w = wb.get_dofs(inner).all("u")
        self._ties = [] if self.copies == 1 else self._cyclic_ties()
        self.w0 = self._project_periodic(lambda p: imperfection_field(scene, p))
        self.problem = FvKProblem(self.space, scene.material, w0=self.w0)
        slaves = {slave for slave, _, _ in self._ties}
        masters = {int(m) for _, ms, _ in self._ties for m in ms}
        # zero_mean eliminates the first DOF of the set, which must not be a tie's master.
        rim = [int(d) for d in self.space.w_dofs(inner_w) if d not in slaves]
        self._inner_w = np.array(sorted(rim, key=lambda d: d in masters))

    def _cyclic_ties(self) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """``(slave, masters, coefficients)`` identifying the cut ``theta = Theta`` with ``0``."""
        mesh, space, angle = self.mesh, self.space, self.angle
        ub, wb = space.membrane_basis, space.bending_basis
        on_first = mesh.facets_satisfying(lambda p: np.abs(p[1]) < 1e-10)
        on_second = mesh.facets_satisfying(
            lambda p: np.abs(-np.sin(angle) * p[0] + np.cos(angle) * p[1]) < 1e-10
        )

        def by_radius(dofs, locations):
            return {round(float(np.hypot(*locations[:, d])), 9): d for d in dofs}

        ties = []
        c, s = np.cos(angle), np.sin(angle)
        masters = [by_radius(ub.get_dofs(on_first).all(f"u^{k + 1}"), ub.doflocs) for k in range(2)]
        rotation = np.array([[c, -s], [s, c]])
        for k in range(2):
            for radius, slave in by_radius(ub.get_dofs(on_second).all(f"u^{k + 1}"),
                                           ub.doflocs).items():
                ties.append((slave, np.array([masters[0][radius], masters[1][radius]]),
                             rotation[k]))
        # Edge-normal DOF signs: a linear function whose normal derivative on the cut is +1.
        sign_first = space.project_w(lambda p: p[1])
        sign_second = space.project_w(lambda p: -s * p[0] + c * p[1])
        for name, sign in (("u", False), ("u_n", True)):
            first = by_radius(wb.get_dofs(on_first).all(name), wb.doflocs)
            second = by_radius(wb.get_dofs(on_second).all(name), wb.doflocs)
            for radius, slave in second.items():
                master = first[radius]
                factor = np.sign(sign_second[slave] * sign_first[master]) if sign else 1.0
                ties.append((space.n_u + slave, np.array([space.n_u + master]),
                             np.array([factor])))
        return ties

    def _project_periodic(self, fun) -> np.ndarray:
        """L2 projection onto the bending space restricted by the cyclic ties.

        Projecting a sector without the ties would treat the cuts as boundaries and give
        a different ``w0`` near them than the full annulus does; within the tied space the
        projection of an ``m``-periodic function equals the full annulus' projection.
        """
        if not self._ties:
            return self.space.project_w(fun)
        wb = self.space.bending_basis
        constraints = Constraints(self.space.size)
        for slave, masters, coefficients in self._ties:
            constraints.tie(slave, masters, coefficients)
        tied = constraints.build()
        columns = tied.columns_of(slice(self.space.n_u, self.space.size))
        T_w = tied.T[self.space.n_u :][:, columns]
        mass = asm(BilinearForm(lambda u, v, _: u * v), wb)
        load = asm(LinearForm(lambda v, w: fun(w.x) * v), wb)
        return T_w @ factorize(T_w.T @ mass @ T_w).solve(T_w.T @ load)

    def follow(
        self,
        on_step: Callable[[Step], None] | None = None,
        start: PathState | None = None,
        **path_options,
    ) -> list[Step]:
        """Follow the scene's branch of minima from the reference state to ``delta_max``.

        The scene's ``first_step`` and ``max_step``, a saddle-escape amplitude of one
        thickness and an energy floor of ``1e-6 B`` are used; ``path_options`` override
        fields of :class:`annulus.continuation.PathOptions`.  See
        :func:`annulus.continuation.follow` for ``on_step``, ``start`` and the errors.
        """
        scene = self.scene
        options = PathOptions(**{"first_step": scene.first_step, "max_step": scene.max_step,
                                 "escape_amplitude": scene.t, **path_options})
        newton = NewtonOptions(energy_scale=1e-6 * scene.material.B)
        return follow(self.problem, self.constraint, scene.delta_max, self.reference_state(),
                      options, newton, on_step, start)

    def reference_state(self) -> np.ndarray:
        """The stress-free start: ``u = 0`` and ``w = w0``."""
        return self.space.join(np.zeros(self.space.n_u), self.w0)

    def ring(self, j: int) -> np.ndarray:
        """Node indices of ring ``j`` (0: inner rim, n_r: outer rim), by increasing theta.

        For a sector the node on the second cut is left out (it is the image of the first).
        """
        per_ring = self.columns if self.copies == 1 else self.columns + 1
        return j * per_ring + np.arange(self.columns)

    def full_ring(self, nodal: np.ndarray, j: int) -> np.ndarray:
        """Ring ``j`` of a nodal point field ``(2 or 3, n_nodes)`` over the full annulus.

        A sector's ring is rotated ``copies - 1`` times about the axis, which is exact for
        the cyclically symmetric state.
        """
        part = nodal[:, self.ring(j)]
        copies = []
        for k in range(self.copies):
            c, s = np.cos(k * self.angle), np.sin(k * self.angle)
            rotated = part.copy()
            rotated[0], rotated[1] = c * part[0] - s * part[1], s * part[0] + c * part[1]
            copies.append(rotated)
        return np.hstack(copies)

    def constraint(self, delta: float) -> AffineConstraint:
        """Inner rim drawn in by ``delta`` onto the cylinder of radius 1 - delta."""
        ub = self.space.membrane_basis
        constraints = Constraints(self.space.size)
        fixed = set()
        for k, trig in ((0, np.cos), (1, np.sin)):
            dofs = self._inner_u[k]
            theta = np.arctan2(ub.doflocs[1, dofs], ub.doflocs[0, dofs])
            constraints.fix(dofs, -delta * trig(theta))
            fixed.update(int(d) for d in dofs)
        for slave, masters, coefficients in self._ties:
            if slave not in fixed:
                constraints.tie(slave, masters, coefficients)
        constraints.zero_mean(self._inner_w)
        return constraints.build()


def imperfection_field(scene: Scene, p: np.ndarray) -> np.ndarray:
    """Stress-free reference deflection ``w0(x)`` in metres.

    ``mode M``: ``A t cos(M theta) f(r)``; ``random``: ``A t sum_k a_k cos(k theta + phi_k) f(r)``
    over ``k`` in ``mode_band`` with weights ``k**-slope`` normalised to unit maximum, random
    phases and signs from ``seed``.  The radial profile ``f = (1 + (r - 1)/w) / 2`` is smooth and
    vanishes at no boundary; it grows outward like the opening of a cone.
    """
    r, theta = np.hypot(p[0], p[1]), np.arctan2(p[1], p[0])
    profile = 0.5 * (1.0 + (r - 1.0) / scene.w)
    amplitude = scene.amplitude * scene.t
    mode = scene.imposed_mode
    if mode is not None:
        return amplitude * np.cos(mode * theta) * profile
    if scene.imperfection == "none" or amplitude == 0.0:
        return 0.0 * r
    rng = np.random.default_rng(scene.seed)
    ks = np.arange(scene.mode_band[0], scene.mode_band[1] + 1)
    weights = ks.astype(float) ** -scene.spectral_slope * rng.standard_normal(ks.size)
    phases = rng.uniform(0, 2 * np.pi, ks.size)
    series = sum(a * np.cos(k * theta + ph) for k, a, ph in zip(ks, weights, phases, strict=True))
    return amplitude * series / np.sum(np.abs(weights)) * profile
