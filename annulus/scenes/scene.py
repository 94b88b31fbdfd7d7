"""The inputs of an inner-Lamé run: the :class:`Scene` and how it is read from TOML.

A scene is a frozen description (sheet, material, imperfection, mesh, path); it is
checked once, when it is built, so every later stage can trust it.  The discretized
problem it describes is :class:`annulus.scenes.inner_lame.InnerLame`.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path

from ..engine.material import Material
from ..engine.space import BENDING_ELEMENTS, MEMBRANE_ELEMENTS

#: The problems a scene can pose (:mod:`annulus.scenes.inner_lame`, :mod:`annulus.scenes.lame`).
PROBLEMS = ("inner-lame", "lame")
#: The inner-rim conditions (:mod:`annulus.scenes.inner_lame` implements them).
RIMS = ("inner-lame", "clamped", "slip")
#: Widest annulus a scene meshes (inner radii); the paper's widths are 0.2-1.67.
MAX_WIDTH = 1e3
#: Fewest elements per wavelength 2 pi / m along the inner rim a scene accepts.
MIN_ELEMENTS_PER_WAVELENGTH = 6
#: Elements per wavelength (and per unit width) at which the outer-region energy of the
#: representative sample (w = 1, t = 6.67e-4, m = 25) is within 1 % of a 48-element
#: reference at Delta = 0.2 (``annulus bench``, docs/performance.md).
ONE_PERCENT_RESOLUTION = 24
#: Bending elements whose DOFs the cyclic ties of a sector know (a scene may use any of
#: :data:`annulus.engine.space.BENDING_ELEMENTS` on the full annulus).
SECTOR_BENDING_ELEMENTS = ("morley", "dkt")
#: Kinematics of the sheet: FvK (default) or geometrically exact (:mod:`annulus.engine.exact`,
#: docs/exact.md), whose three displacement components are all Argyris.
KINEMATICS = ("fvk", "exact")


def check_sheet(w: float, t: float, E: float, nu: float) -> None:
    """The checks on the sheet shared by ``annulus run`` and ``annulus model``.

    Raises
    ------
    ValueError
        Unless ``w > 0``, ``0 < t < w`` and ``E``, ``nu`` make a :class:`Material`.
    """
    Material(E, nu, t)
    if not w > 0:
        raise ValueError(f"w (width) must be > 0, got {w}")
    if t >= w:
        raise ValueError(f"t (thickness) must be < w = {w}, got {t}")


def check_contraction(delta: float, name: str = "delta") -> None:
    """Raise ValueError unless ``0 < delta < 1`` (at 1 the inner rim shrinks to the axis)."""
    if not 0 < delta < 1:
        raise ValueError(f"{name} must lie in (0, 1), got {delta}")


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
        ``"mode M"``, ``"random"``, ``"none"``, ``"eigen M"`` (the linear buckling mode of
        wavenumber ``M`` of the flat state on the scene's mesh) or ``"eigen"`` (the
        critical one, full annulus only; :mod:`annulus.scenes.buckling`).
    amplitude : float
        Imperfection amplitude in units of ``t``.
    seed : int
        Seed of the ``random`` imperfection, >= 0.
    mode_band : tuple of int
        Azimuthal modes ``[m_lo, m_hi]`` of the ``random`` imperfection.
    spectral_slope : float
        Mode weights of ``random`` scale as ``k**-spectral_slope``.
    random_weights : str
        ``"normal"`` (default): each weight of ``random`` also has a standard normal factor;
        ``"equal"``: only its sign, so no wavenumber of the band dominates the start.
    noise : float
        Amplitude (units of ``t``) of the ``random`` field of ``mode_band``, ``seed`` and
        ``spectral_slope`` added to a ``mode``, ``eigen`` or ``none`` imperfection, so that
        a symmetric start can leave its symmetry (full annulus).
    n_r, n_theta : int
        Element rows across the width and columns around the circle.
    grading : float
        Radial grading toward the inner rim, in [0, 1).
    membrane_order : int
        Lagrange order of the membrane, 1-3 (3: no membrane locking, docs/theory.md).
    bending : str
        Bending element, a key of :data:`annulus.engine.space.BENDING_ELEMENTS`
        (``"morley"``, ``"dkt"``; docs/elements.md compares them).
    first_step, max_step : float
        First and largest contraction increment.
    elements_per_wavelength : int, optional
        With a ``mode M`` imperfection, set the mesh from the wavelength instead of
        ``n_r``/``n_theta``: ``n_theta = N M`` and ``n_r = max(2, round(N w))``.
        :data:`ONE_PERCENT_RESOLUTION` reaches 1 % on the outer-region energy of the
        representative sample (docs/performance.md).
    problem : str
        ``"inner-lame"`` (the paper's: the inner rim drawn in by Delta) or ``"lame"`` (the
        classical Lamé problem: tensions at both rims, :mod:`annulus.scenes.lame`).
    tension_in, tension_out : float
        Rim tensions (N/m) of the ``"lame"`` problem; the path steps the ratio
        ``tau = T_in / T_out`` from 0 to ``tension_in / tension_out`` at fixed ``tension_out``
        (``first_step`` and ``max_step`` are then increments of ``tau``).
    rim : str
        Inner-rim condition: ``"inner-lame"`` (the paper's), ``"clamped"`` or ``"slip"``
        (:mod:`annulus.scenes.inner_lame`).
    sector : int, optional
        Simulate ``sector`` wavelengths of a ``mode M`` scene with cyclic symmetry
        (``M`` must be a multiple of it, and ``n_theta`` of ``M / sector``); energies
        are reported for the full annulus.  :func:`load_scene` gives a sector scene
        without a mesh :data:`ONE_PERCENT_RESOLUTION` elements per wavelength.
    protocol : str
        ``"static"`` (quasi-static path following) or ``"dynamic"`` (implicit dynamics with
        the rim ramped over ``ramp_time``, docs/dynamics.md).  The keys below act only on
        ``"dynamic"``.
    density : float
        Mass density (kg/m^3; the paper's 1000).
    ramp_time : float
        Duration T (s) of the smooth-step ramp of the rim to ``delta_max`` (paper: 20 s for
        thick sheets, 80 s for the thinnest).
    damping : float
        Mass-proportional damping rate c (1/s); 5 by default: about critical for the
        wrinkle modes selected at the default thickness (docs/dynamics.md).
    scheme : str
        ``"backward_euler"`` (dissipative, default) or ``"average_acceleration"``.
    time_step, max_time_step, min_time_step : float
        First, largest and smallest time step (s); steps halve on rejection, double when easy.
    step_tolerance : float
        Local error control of the time step: the largest error estimate of a step relative
        to its motion (mass norm, docs/dynamics.md "Error-controlled time step"); 0 turns
        it off (steps then only halve and double as above).
    inplane_inertia : bool
        Give the membrane its mass too (slower; off by default, docs/dynamics.md).
    dynamic_until : float
        Hybrid protocol: dynamics until Delta reaches this value, then quasi-static path
        following to ``delta_max``; the default 1 exceeds any ``delta_max`` (fully dynamic).
    end_delta : float
        Dynamic protocol: the run ends when Delta reaches this value, on the unchanged ramp
        ``delta_max s(t / ramp_time)`` (so a run to ``end_delta`` is the first part of the
        run to ``delta_max``); the default 1 exceeds any ``delta_max`` (the ramp's end).
    output_every : int
        Full measurements and a ParaView frame every this many time steps (and at the end).
    kinematics : str
        ``"fvk"`` (default) or ``"exact"``: geometrically exact strains and curvatures on
        three Argyris components (:mod:`annulus.scenes.exact_sheet`, docs/exact.md).  Exact
        mode runs the inner-Lamé problem (static or dynamic) with every rim, imperfection
        and ``noise``, ``bending = "argyris"`` and the default ``membrane_order``; the
        ``lame`` problem is FvK only.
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
    random_weights: str = "normal"
    noise: float = 0.0
    n_r: int = 10
    n_theta: int = 192
    grading: float = 0.0
    membrane_order: int = 3
    bending: str = "morley"
    first_step: float = 1e-4
    max_step: float = 0.02
    elements_per_wavelength: int | None = None
    problem: str = "inner-lame"
    tension_in: float = 0.0
    tension_out: float = 0.0
    rim: str = "inner-lame"
    sector: int | None = None
    protocol: str = "static"
    density: float = 1000.0
    ramp_time: float = 20.0
    damping: float = 5.0
    scheme: str = "backward_euler"
    time_step: float = 0.01
    max_time_step: float = 0.2
    min_time_step: float = 1e-6
    step_tolerance: float = 0.0
    inplane_inertia: bool = False
    dynamic_until: float = 1.0
    end_delta: float = 1.0
    output_every: int = 10
    kinematics: str = "fvk"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{f.name} must be finite, got {value}")
        check_sheet(self.w, self.t, self.E, self.nu)
        if self.w > MAX_WIDTH:
            raise ValueError(f"w (width) must be <= {MAX_WIDTH:g} inner radii for a mesh, got "
                             f"{self.w:g}: wider sheets put the rim's elements below the "
                             "round-off of the outer ones' coordinates")
        check_contraction(self.delta_max, "delta_max")
        if self.bending not in BENDING_ELEMENTS:
            raise ValueError(
                f"bending must be one of {list(BENDING_ELEMENTS)}, got {self.bending!r}"
            )
        if self.n_r < 2 or self.n_theta < 8:
            raise ValueError(f"mesh needs n_r >= 2 and n_theta >= 8, got {self.n_r}x{self.n_theta}")
        if not 0 <= self.grading < 1:
            raise ValueError(f"grading must lie in [0, 1) (1 collapses the inner row), got "
                             f"{self.grading}")
        if self.membrane_order not in MEMBRANE_ELEMENTS:
            raise ValueError(f"membrane_order must be one of {sorted(MEMBRANE_ELEMENTS)}, got "
                             f"{self.membrane_order}")
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0 (a numpy seed), got {self.seed}")
        if self.amplitude < 0:
            raise ValueError(f"amplitude must be >= 0 (units of t), got {self.amplitude}")
        if self.noise < 0:
            raise ValueError(f"noise must be >= 0 (units of t), got {self.noise}")
        if self.noise and (self.imperfection.split()[:1] == ["random"] or self.sector is not None):
            raise ValueError("noise adds the random field to a 'mode M', 'eigen' or 'none' "
                             "imperfection of a full annulus (a sector's ties would "
                             "remove it; with 'random', raise amplitude instead)")
        if not 0 < self.first_step <= self.max_step:
            raise ValueError("need 0 < first_step <= max_step")
        lo, hi = self.mode_band
        if not 2 <= lo <= hi:
            raise ValueError(f"mode_band must satisfy 2 <= m_lo <= m_hi, got {self.mode_band}")
        if self.random_weights not in ("normal", "equal"):
            raise ValueError(
                f"random_weights must be 'normal' or 'equal', got {self.random_weights!r}")
        if self.problem not in PROBLEMS:
            raise ValueError(f"problem must be one of {list(PROBLEMS)}, got {self.problem!r}")
        if self.problem == "lame":
            if not (self.tension_out > 0 and self.tension_in > 0):
                raise ValueError("problem = 'lame' needs tension_in > 0 and tension_out > 0 "
                                 f"(N/m), got {self.tension_in} and {self.tension_out}")
            if self.tension_in / self.tension_out >= 1.0 + self.w:
                raise ValueError(
                    f"tension_in / tension_out = {self.tension_in / self.tension_out:g} must be "
                    f"< 1 + w = {1.0 + self.w:g}: beyond it a bendable sheet under dead rim "
                    "loads has no equilibrium (docs/scenes.md)")
            if self.protocol != "static":
                raise ValueError("the dynamic protocol ramps the inner rim's Delta; the lame "
                                 "problem runs with protocol = 'static'")
            if self.rim != "inner-lame":
                raise ValueError("rim conditions belong to the inner-lame problem; the lame "
                                 f"problem's rims carry tensions (got rim = {self.rim!r})")
        elif self.tension_in or self.tension_out:
            raise ValueError("tension_in and tension_out need problem = 'lame'")
        if self.rim not in RIMS:
            raise ValueError(f"rim must be one of {list(RIMS)}, got {self.rim!r}")
        if self.rim == "slip" and self.sector is not None:
            raise ValueError("rim = 'slip' needs the full annulus: a sliding rim collapses "
                             "into a fold, which no cyclic sector can hold; drop sector")
        self._check_dynamics()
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
        self._check_kinematics()
        if self.sector is not None:
            if self.kinematics == "fvk" and self.bending not in SECTOR_BENDING_ELEMENTS:
                raise ValueError(f"sector needs bending in {list(SECTOR_BENDING_ELEMENTS)} "
                                 f"(cyclic ties of its DOFs), got {self.bending!r}")
            if self.sector < 1:
                raise ValueError(f"sector (wavelengths simulated) must be >= 1, got {self.sector}")
            if mode is None:
                raise ValueError("sector needs a 'mode M' or 'eigen M' imperfection: the "
                                 "symmetry is 2 pi / M")
            if mode % self.sector or self.n_theta % (mode // self.sector):
                raise ValueError(
                    f"sector = {self.sector} must divide the mode {mode}, and mode/sector = "
                    f"{mode / self.sector:g} must divide n_theta = {self.n_theta}"
                )
        if self.imperfection.startswith("eigen") and self.n_theta % 2:
            raise ValueError(f"an 'eigen' imperfection needs an even n_theta (its Bloch strip "
                             f"is two columns wide), got {self.n_theta}")
        if mode is not None and self.n_theta / mode < MIN_ELEMENTS_PER_WAVELENGTH:
            raise ValueError(
                f"n_theta = {self.n_theta} gives {self.n_theta / mode:.1f} elements per "
                f"wavelength of mode {mode}; at least {MIN_ELEMENTS_PER_WAVELENGTH} are needed"
            )

    def _check_kinematics(self) -> None:
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {list(KINEMATICS)}, got "
                             f"{self.kinematics!r}")
        if self.kinematics == "fvk":
            return
        refused = [
            (self.bending != "argyris", f"bending = {self.bending!r} is an FvK deflection "
             "element; exact mode puts every component in Argyris (bending = 'argyris')"),
            (self.membrane_order != 3, "membrane_order belongs to FvK's membrane space; exact "
             "mode has none (leave it out)"),
        ]
        for failed, reason in refused:
            if failed:
                raise ValueError(f"kinematics = 'exact' does not support {reason}")

    def _check_dynamics(self) -> None:
        if self.protocol not in ("static", "dynamic"):
            raise ValueError(f"protocol must be 'static' or 'dynamic', got {self.protocol!r}")
        if self.scheme not in ("backward_euler", "average_acceleration"):
            raise ValueError("scheme must be 'backward_euler' or 'average_acceleration', "
                             f"got {self.scheme!r}")
        if self.density <= 0 or self.ramp_time <= 0:
            raise ValueError(f"density and ramp_time must be > 0, got {self.density}, "
                             f"{self.ramp_time}")
        if self.damping < 0:
            raise ValueError(f"damping must be >= 0 (1/s), got {self.damping}")
        if not 0 < self.min_time_step <= self.time_step <= self.max_time_step:
            raise ValueError("need 0 < min_time_step <= time_step <= max_time_step")
        if not 0 <= self.step_tolerance < 1:
            raise ValueError(
                f"step_tolerance must be in [0, 1) (0: off), got {self.step_tolerance}")
        if self.dynamic_until <= 0:
            raise ValueError(f"dynamic_until must be > 0, got {self.dynamic_until}")
        if self.end_delta <= 0:
            raise ValueError(f"end_delta must be > 0, got {self.end_delta}")
        if self.end_delta < self.delta_max and (
                self.protocol != "dynamic" or self.dynamic_until < self.delta_max):
            raise ValueError("end_delta < delta_max ends a fully dynamic run early; with the "
                             "static protocol or a hybrid (dynamic_until) lower delta_max")
        if self.output_every < 1:
            raise ValueError(f"output_every must be >= 1, got {self.output_every}")

    @property
    def imposed_mode(self) -> int | None:
        """The mode of a ``"mode M"`` or ``"eigen M"`` imperfection, else None."""
        kind, *rest = self.imperfection.split() or [""]
        if kind in ("mode", "eigen") and rest:
            if len(rest) != 1 or not (rest[0].isascii() and rest[0].isdigit()) or int(rest[0]) < 2:
                raise ValueError(f"imperfection '{kind} M' needs an integer M >= 2, got {rest}")
            return int(rest[0])
        if kind not in ("random", "none", "eigen") or rest:
            raise ValueError(
                "imperfection must be 'mode M', 'eigen M', 'eigen', 'random' or 'none', "
                f"got {self.imperfection!r}"
            )
        return None

    @property
    def load_max(self) -> float:
        """Where the path ends: ``delta_max``, or ``tension_in / tension_out`` (problem lame)."""
        return self.tension_in / self.tension_out if self.problem == "lame" else self.delta_max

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
    text = resources.files("annulus.scenes").joinpath("default.toml").read_text()
    return tomllib.loads(text)


def load_scene(
    path: str | Path | None = None,
    overrides: dict | None = None,
    notes: list[str] | None = None,
) -> Scene:
    """Build a :class:`Scene` from the defaults, a TOML file and command-line overrides.

    The mesh: ``n_r``/``n_theta`` given in the file or the overrides are used as they are
    (and must fit the scene); ``elements_per_wavelength`` sets them instead, and giving
    both is refused unless they agree.  A ``sector`` scene given no mesh at all takes
    :data:`ONE_PERCENT_RESOLUTION` elements per wavelength (the packaged default mesh is
    for the full annulus and rarely fits a sector).

    Parameters
    ----------
    path : str or Path, optional
        Scene file (TOML); its keys override the packaged ``default.toml``.
    overrides : dict, optional
        Keys that override the file (None values are ignored).
    notes : list, optional
        Receives one line per choice made for the user (the mesh of a sector scene).

    Raises
    ------
    ValueError
        Unknown keys, a missing or malformed file, or out-of-range values.
    """
    table = default_scene_table()
    given: dict = {}
    if path is not None:
        try:
            given.update(tomllib.loads(Path(path).read_text()))
        except FileNotFoundError:
            raise ValueError(f"scene file {path} does not exist") from None
        except IsADirectoryError:
            raise ValueError(f"scene file {path} is a folder, not a TOML file") from None
        except OSError as err:
            raise ValueError(f"scene file {path} cannot be read: {err.strerror}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"scene file {path} is not valid TOML: {err}") from None
    given.update({k: v for k, v in (overrides or {}).items() if v is not None})
    # A run's own params (Scene.to_dict) carry the default delta_max back in: only a
    # different value is a request the lame problem cannot honour.
    delta_max = given.get("delta_max", Scene.delta_max)
    if given.get("problem") == "lame" and delta_max != Scene.delta_max:
        raise ValueError("delta_max belongs to the inner-lame problem; the lame problem is "
                         "loaded by tension_in and tension_out")
    table.update(given)
    known = {f.name for f in fields(Scene)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ValueError(f"unknown scene keys {unknown}; known keys are {sorted(known)}")
    typed = {key: _typed(key, value) for key, value in table.items()}
    mesh_given = sorted({"n_r", "n_theta"} & set(given))
    chosen = (given.get("sector") is not None and not mesh_given
              and "elements_per_wavelength" not in given)
    if chosen:
        typed["elements_per_wavelength"] = ONE_PERCENT_RESOLUTION
    if typed.get("kinematics") == "exact" and "bending" not in given:
        typed["bending"] = "argyris"  # exact mode has one element for all three components
    scene = Scene(**typed)
    if mesh_given and typed.get("elements_per_wavelength") is not None:
        clash = {k: typed[k] for k in mesh_given if typed[k] != getattr(scene, k)}
        if clash:
            raise ValueError(
                f"elements_per_wavelength = {scene.elements_per_wavelength} sets n_r = "
                f"{scene.n_r}, n_theta = {scene.n_theta}, but {clash} was given: give one or "
                "the other"
            )
    if chosen and notes is not None:
        notes.append(f"sector scene without a mesh: ONE_PERCENT_RESOLUTION = "
                     f"{ONE_PERCENT_RESOLUTION} elements per wavelength, n_r = {scene.n_r}, "
                     f"n_theta = {scene.n_theta}")
    return scene


def _typed(key: str, value):
    """``value`` checked against the type of the Scene field ``key`` (ints are valid floats)."""
    default = {f.name: f.default for f in fields(Scene)}[key]
    if key == "sector" and value is None:
        return None
    expected = type(default) if default is not None else int
    if expected is float and isinstance(value, int | float) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            raise ValueError(f"{key} = {value} is too large for a float") from None
    if expected is tuple:
        if (isinstance(value, list | tuple) and len(value) == 2
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
            return tuple(value)
        raise ValueError(f"{key} must be a pair of integers [m_lo, m_hi], got {value!r}")
    if expected is bool and isinstance(value, bool):
        return value
    if isinstance(value, expected) and not isinstance(value, bool):
        return value
    raise ValueError(f"{key} must be of type {expected.__name__}, got {value!r}")
