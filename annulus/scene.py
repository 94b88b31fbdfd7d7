"""The inner-Lamé scene: annulus, imperfection, boundary conditions, measurement rings.

Inner rim (r = 1): u_r = -Delta and u_theta = 0 at every membrane DOF, w free; the
rigid vertical translation is removed by requiring the mean of the nodal
deflections on the inner rim to vanish (``Constraints.zero_mean``), which pins no
point and does not bias the shape.  Outer rim (r = 1 + w): free.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np

from .constraints import AffineConstraint, Constraints
from .material import Material
from .mesh import annulus
from .problem import FvKProblem
from .space import FvKSpace

#: Fewest elements per wavelength 2 pi / m along the inner rim a scene accepts.
MIN_ELEMENTS_PER_WAVELENGTH = 6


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
    """

    w: float = 1.0
    t: float = 2.67e-3
    E: float = 0.907125e6
    nu: float = 0.475
    delta_max: float = 0.267
    imperfection: str = "mode 12"
    amplitude: float = 0.5
    seed: int = 0
    mode_band: tuple[int, int] = (2, 40)
    spectral_slope: float = 0.0
    n_r: int = 10
    n_theta: int = 192
    grading: float = 0.0
    membrane_order: int = 3
    first_step: float = 1e-4
    max_step: float = 0.02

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
    if "mode_band" in table:
        table["mode_band"] = tuple(table["mode_band"])
    try:
        return Scene(**table)
    except TypeError as err:
        raise ValueError(f"bad scene value: {err}") from None


class InnerLame:
    """The discretized scene: mesh, spaces, FvK problem and the boundary conditions at Delta.

    Parameters
    ----------
    scene : Scene
        The inputs.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.mesh = annulus(scene.w, scene.n_r, scene.n_theta, scene.grading)
        self.space = FvKSpace(self.mesh, scene.membrane_order)
        self.radii = np.unique(np.round(np.hypot(*self.mesh.p), 12))
        self.w0 = self.space.project_w(lambda p: imperfection_field(scene, p))
        self.problem = FvKProblem(self.space, scene.material, w0=self.w0)
        ub, wb = self.space.membrane_basis, self.space.bending_basis
        inner = self.mesh.facets_satisfying(lambda p: np.hypot(p[0], p[1]) < 1.0 + 1e-9)
        self._inner_u = {c: ub.get_dofs(inner).all(f"u^{c + 1}") for c in range(2)}
        self._inner_w = self.space.w_dofs(wb.get_dofs(inner).all("u"))

    def reference_state(self) -> np.ndarray:
        """The stress-free start: ``u = 0`` and ``w = w0``."""
        return self.space.join(np.zeros(self.space.n_u), self.w0)

    def ring(self, j: int) -> np.ndarray:
        """Node indices of ring ``j`` (0: inner rim, n_r: outer rim), by increasing theta."""
        n = self.scene.n_theta
        return j * n + np.arange(n)

    def constraint(self, delta: float) -> AffineConstraint:
        """Inner rim drawn in by ``delta`` onto the cylinder of radius 1 - delta."""
        ub = self.space.membrane_basis
        constraints = Constraints(self.space.size)
        x, y = ub.doflocs[0, self._inner_u[0]], ub.doflocs[1, self._inner_u[0]]
        theta = np.arctan2(y, x)
        constraints.fix(self._inner_u[0], -delta * np.cos(theta))
        x, y = ub.doflocs[0, self._inner_u[1]], ub.doflocs[1, self._inner_u[1]]
        theta = np.arctan2(y, x)
        constraints.fix(self._inner_u[1], -delta * np.sin(theta))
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
