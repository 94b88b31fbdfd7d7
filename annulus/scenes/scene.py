"""The inputs of a run: the :class:`Scene`, its keys, and how it is read from TOML.

A scene is a frozen description (sheet, material, imperfection, mesh, path, problem,
dynamics, kinematics); it is checked once, when it is built, so every later stage can
trust it.  Each key is declared once, as a :class:`Scene` field with its metadata: its
group, help text, command-line flag and case-id default.  :func:`scene_keys` lists them;
:func:`run_flags`, :func:`id_defaults` and :func:`key_table` give the ``annulus run``
flags, the frozen defaults of ``annulus sweep``'s case ids and the docs' key table.  The
discretized problem a scene describes is built by :func:`annulus.scenes.discretize`.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import textwrap
import tomllib
from dataclasses import asdict, dataclass, field, fields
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


#: The scene's groups of keys, in the order the docs list them, with what each holds.
GROUPS = {
    "sheet": "the annulus and its material",
    "path": "where the load path ends and how it steps",
    "imperfection": "the stress-free start",
    "mesh": "the mesh and its elements",
    "problem": "which problem the rims pose",
    "dynamics": "the dynamic protocol",
    "kinematics": "FvK or geometrically exact strains",
}

#: ``id_default`` of a key that has no frozen case-id default (:func:`id_defaults`).
NO_ID_DEFAULT = object()


def _key(default, group: str, help: str, doc: str = "", flag: type | None = None,
         id_default=NO_ID_DEFAULT):
    """A :class:`Scene` field with its metadata (:class:`SceneKey` lists what each means)."""
    if group not in GROUPS:
        raise ValueError(f"scene key group {group!r} is not one of {list(GROUPS)}")
    return field(default=default, metadata={"group": group, "help": help, "doc": doc or help,
                                            "flag": flag, "id_default": id_default})


class _ResolvedMesh(type):
    """Builds a :class:`Scene` from its keys after :func:`resolve_mesh`.

    ``Scene(..., elements_per_wavelength=N)`` (and :func:`dataclasses.replace`) thus get the
    mesh the wavelength sets, while the frozen instance is never changed once built.
    """

    def __call__(cls, **keys):
        return super().__call__(**resolve_mesh(keys))


def resolve_mesh(keys: dict) -> dict:
    """``keys`` with ``n_r``, ``n_theta`` set from ``elements_per_wavelength``, if it is given.

    ``n_theta = N M`` and ``n_r = max(2, round(N w))`` for ``N = elements_per_wavelength``
    and the mode ``M`` of a ``"mode M"`` or ``"eigen M"`` imperfection.

    Raises
    ------
    ValueError
        If ``N`` is below :data:`MIN_ELEMENTS_PER_WAVELENGTH` or the imperfection has no mode.
    """
    n = keys.get("elements_per_wavelength")
    if n is None:
        return keys
    if isinstance(n, bool) or not isinstance(n, int) or n < MIN_ELEMENTS_PER_WAVELENGTH:
        raise ValueError(f"elements_per_wavelength must be an integer >= "
                         f"{MIN_ELEMENTS_PER_WAVELENGTH}, got {n!r}")
    imperfection = keys.get("imperfection", Scene.imperfection)
    mode = imposed_mode(imperfection)
    if mode is None:
        raise ValueError(f"elements_per_wavelength = {n} sets the mesh from the mode M of a "
                         f"'mode M' or 'eigen M' imperfection; imperfection = "
                         f"{imperfection!r} has none (give n_r and n_theta instead)")
    w = keys.get("w", Scene.w)
    return {**keys, "n_theta": n * mode, "n_r": max(2, round(n * w))}


def imposed_mode(imperfection: str) -> int | None:
    """The mode ``M`` of a ``"mode M"`` or ``"eigen M"`` imperfection, else None.

    Raises
    ------
    ValueError
        If ``imperfection`` is none of ``"mode M"``, ``"eigen M"``, ``"eigen"``,
        ``"random"``, ``"none"`` with a whole number ``M >= 2``.
    """
    kind, *rest = imperfection.split() or [""]
    if kind in ("mode", "eigen") and rest:
        needs = f"imperfection '{kind} M' needs an integer M >= 2"
        if len(rest) != 1:
            raise ValueError(f"{imperfection}: M must be one whole number ({needs})")
        if not (rest[0].isascii() and rest[0].isdigit()):
            raise ValueError(f"{kind} {rest[0]}: M must be a whole number ({needs})")
        if int(rest[0]) < 2:
            raise ValueError(f"{kind} {rest[0]}: M must be at least 2 ({needs})")
        return int(rest[0])
    if kind not in ("random", "none", "eigen") or rest:
        raise ValueError("imperfection must be 'mode M', 'eigen M', 'eigen', 'random' or "
                         f"'none', got {imperfection!r}")
    return None


@dataclass(frozen=True, kw_only=True)
class Scene(metaclass=_ResolvedMesh):
    """Every input of an inner-Lamé run (SI units, lengths in inner radii).

    Each field carries its metadata (group, help text, command-line flag, case-id default;
    :func:`scene_keys`), and each group of fields is checked by the method that follows it,
    when the scene is built.  Keyword arguments only.
    """

    # -- sheet -------------------------------------------------------------------------
    w: float = _key(1.0, "sheet", "annulus width (inner radii, m)", flag=float, id_default=1.0)
    t: float = _key(2.67e-3, "sheet", "thickness (m)", flag=float, id_default=0.00267)
    E: float = _key(0.907125e6, "sheet", "Young's modulus (Pa)", flag=float,
                    id_default=907125.0)
    nu: float = _key(0.475, "sheet", "Poisson ratio", flag=float, id_default=0.475)

    def _check_sheet(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{f.name} must be finite, got {value}")
        check_sheet(self.w, self.t, self.E, self.nu)
        if self.w > MAX_WIDTH:
            raise ValueError(f"w (width) must be <= {MAX_WIDTH:g} inner radii for a mesh, got "
                             f"{self.w:g}: wider sheets put the rim's elements below the "
                             "round-off of the outer ones' coordinates")

    # -- path (delta_max, first_step, max_step) ---------------------------------------
    delta_max: float = _key(
        0.267, "path", "final contraction Delta of the inner rim (inner radii)",
        "Final contraction of the inner rim (paper: 0.267).", flag=float, id_default=0.267)
    # -- imperfection ------------------------------------------------------------------
    imperfection: str = _key(
        "mode 12", "imperfection", "'mode M', 'eigen M', 'eigen', 'random' or 'none'",
        "``\"mode M\"``, ``\"random\"``, ``\"none\"``, ``\"eigen M\"`` (the linear buckling "
        "mode of wavenumber ``M`` of the flat state on the scene's mesh) or ``\"eigen\"`` "
        "(the critical one, full annulus only; :mod:`annulus.scenes.buckling`).",
        flag=str, id_default="mode 12")
    amplitude: float = _key(5.0, "imperfection", "imperfection amplitude (units of t)",
                            flag=float, id_default=5.0)
    seed: int = _key(0, "imperfection", "seed of the random imperfection (>= 0)", flag=int,
                     id_default=0)
    mode_band: tuple[int, int] = _key(
        (2, 40), "imperfection", "azimuthal modes [m_lo, m_hi] of the random imperfection",
        id_default=[2, 40])
    spectral_slope: float = _key(
        0.0, "imperfection", "mode weights of random scale as k**-spectral_slope",
        id_default=0.0)
    random_weights: str = _key(
        "normal", "imperfection", "'normal' or 'equal' weights of the random series",
        "``\"normal\"`` (default): each weight of ``random`` also has a standard normal "
        "factor; ``\"equal\"``: only its sign, so no wavenumber of the band dominates the "
        "start.", flag=str, id_default="normal")
    noise: float = _key(
        0.0, "imperfection",
        "random field (units of t) added to a 'mode M', 'eigen' or 'none' start",
        "Amplitude (units of ``t``) of the ``random`` field of ``mode_band``, ``seed`` and "
        "``spectral_slope`` added to a ``mode``, ``eigen`` or ``none`` imperfection, so that "
        "a symmetric start can leave its symmetry (full annulus).", flag=float,
        id_default=0.0)

    def _check_imperfection(self) -> None:
        imposed_mode(self.imperfection)  # a malformed imperfection raises here
        if self.seed < 0:
            raise ValueError(f"seed must be >= 0 (a numpy seed), got {self.seed}")
        if self.amplitude < 0:
            raise ValueError(f"amplitude must be >= 0 (units of t), got {self.amplitude}")
        if self.noise < 0:
            raise ValueError(f"noise must be >= 0 (units of t), got {self.noise}")
        if self.noise and self.imperfection.split()[:1] == ["random"]:
            raise ValueError(f"noise = {self.noise} adds the random field to a 'mode M', "
                             "'eigen' or 'none' imperfection; with 'random', raise amplitude "
                             "instead")
        lo, hi = self.mode_band
        if not 2 <= lo <= hi:
            raise ValueError(f"mode_band must satisfy 2 <= m_lo <= m_hi, got {self.mode_band}")
        if self.random_weights not in ("normal", "equal"):
            raise ValueError(
                f"random_weights must be 'normal' or 'equal', got {self.random_weights!r}")

    # -- mesh --------------------------------------------------------------------------
    n_r: int = _key(10, "mesh", "element rows across the width", flag=int, id_default=10)
    n_theta: int = _key(192, "mesh", "element columns around the full circle", flag=int,
                        id_default=192)
    grading: float = _key(0.0, "mesh", "radial grading toward the inner rim, in [0, 1)",
                          flag=float, id_default=0.0)
    membrane_order: int = _key(
        3, "mesh", "Lagrange order of the membrane, 1-3",
        "Lagrange order of the membrane, 1-3 (3: no membrane locking, docs/theory.md).",
        id_default=3)
    bending: str = _key(
        "morley", "mesh", "bending element: 'morley', 'dkt' or 'argyris' (docs/elements.md)",
        "Bending element, a key of :data:`annulus.engine.space.BENDING_ELEMENTS` "
        "(``\"morley\"``, ``\"dkt\"``, ``\"argyris\"``; docs/elements.md compares them).",
        flag=str, id_default="morley")

    def _check_mesh(self) -> None:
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
        mode = self.imposed_mode
        if self.imperfection.startswith("eigen") and self.n_theta % 2:
            raise ValueError(f"an 'eigen' imperfection needs an even n_theta (its Bloch strip "
                             f"is two columns wide), got {self.n_theta}")
        if mode is not None and self.n_theta / mode < MIN_ELEMENTS_PER_WAVELENGTH:
            raise ValueError(
                f"n_theta = {self.n_theta} gives {self.n_theta / mode:.1f} elements per "
                f"wavelength of mode {mode}; at least {MIN_ELEMENTS_PER_WAVELENGTH} are needed"
            )

    # -- path --------------------------------------------------------------------------
    first_step: float = _key(1e-4, "path", "first contraction increment", id_default=0.0001)
    max_step: float = _key(0.02, "path", "largest contraction increment", id_default=0.02)

    def _check_path(self) -> None:
        check_contraction(self.delta_max, "delta_max")
        if not 0 < self.first_step <= self.max_step:
            raise ValueError(f"need 0 < first_step <= max_step, got first_step = "
                             f"{self.first_step:g}, max_step = {self.max_step:g}")

    # -- mesh from the wavelength ------------------------------------------------------
    elements_per_wavelength: int | None = _key(
        None, "mesh", "set n_theta = N M, n_r = N w from the mode M",
        "With a ``mode M`` or ``eigen M`` imperfection, set the mesh from the wavelength "
        "instead of ``n_r``/``n_theta``: ``n_theta = N M`` and ``n_r = max(2, round(N w))`` "
        "(:func:`resolve_mesh`).  :data:`ONE_PERCENT_RESOLUTION` reaches 1 % on the "
        "outer-region energy of the representative sample (docs/performance.md).",
        flag=int, id_default=None)
    # -- problem -----------------------------------------------------------------------
    problem: str = _key(
        "inner-lame", "problem",
        "'inner-lame' (Delta prescribed) or 'lame' (rim tensions, docs/scenes.md)",
        "``\"inner-lame\"`` (the paper's: the inner rim drawn in by Delta) or ``\"lame\"`` "
        "(the classical Lamé problem: tensions at both rims, :mod:`annulus.scenes.lame`).",
        flag=str, id_default="inner-lame")
    tension_in: float = _key(
        0.0, "problem", "inner-rim tension T_in (N/m), problem lame",
        "Inner-rim tension (N/m) of the ``\"lame\"`` problem; the path steps the ratio "
        "``tau = T_in / T_out`` from 0 to ``tension_in / tension_out`` at fixed "
        "``tension_out`` (``first_step`` and ``max_step`` are then increments of ``tau``).",
        flag=float, id_default=0.0)
    tension_out: float = _key(0.0, "problem", "outer-rim tension T_out (N/m), problem lame",
                              flag=float, id_default=0.0)
    rim: str = _key(
        "inner-lame", "problem", "inner-rim condition: 'inner-lame', 'clamped' or 'slip'",
        "Inner-rim condition: ``\"inner-lame\"`` (the paper's), ``\"clamped\"`` or "
        "``\"slip\"`` (:mod:`annulus.scenes.inner_lame`).", flag=str, id_default="inner-lame")

    def _check_problem(self) -> None:
        if self.problem not in PROBLEMS:
            raise ValueError(f"problem must be one of {list(PROBLEMS)}, got {self.problem!r}")
        if self.rim not in RIMS:
            raise ValueError(f"rim must be one of {list(RIMS)}, got {self.rim!r}")
        if self.problem != "lame":
            if self.tension_in or self.tension_out:
                raise ValueError(f"tension_in and tension_out need problem = 'lame', got "
                                 f"{self.tension_in} and {self.tension_out} with problem = "
                                 f"{self.problem!r}")
            return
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
                             f"problem runs with protocol = 'static', got {self.protocol!r}")
        if self.rim != "inner-lame":
            raise ValueError("rim conditions belong to the inner-lame problem; the lame "
                             f"problem's rims carry tensions (got rim = {self.rim!r})")

    # -- sector ------------------------------------------------------------------------
    sector: int | None = _key(
        None, "mesh", "simulate this many wavelengths of a 'mode M' scene (cyclic symmetry)",
        "Simulate ``sector`` wavelengths of a ``mode M`` scene with cyclic symmetry (``M`` "
        "must be a multiple of it, and ``n_theta`` of ``M / sector``); energies are reported "
        "for the full annulus.  :func:`load_scene` gives a sector scene without a mesh "
        ":data:`ONE_PERCENT_RESOLUTION` elements per wavelength.", flag=int, id_default=None)

    def _check_sector(self) -> None:
        if self.sector is None:
            return
        if self.sector < 1:
            raise ValueError(f"sector (wavelengths simulated) must be >= 1, got {self.sector}")
        mode = self.imposed_mode
        if mode is None:
            raise ValueError(f"sector needs a 'mode M' or 'eigen M' imperfection (the symmetry "
                             f"is 2 pi / M), got sector = {self.sector} with imperfection = "
                             f"{self.imperfection!r}")
        if self.kinematics == "fvk" and self.bending not in SECTOR_BENDING_ELEMENTS:
            raise ValueError(f"sector needs bending in {list(SECTOR_BENDING_ELEMENTS)} "
                             f"(cyclic ties of its DOFs), got {self.bending!r}")
        if mode % self.sector or self.n_theta % (mode // self.sector):
            raise ValueError(
                f"sector = {self.sector} must divide the mode {mode}, and mode/sector = "
                f"{mode / self.sector:g} must divide n_theta = {self.n_theta}"
            )
        if self.noise:
            raise ValueError(f"noise = {self.noise} needs the full annulus (a sector's ties "
                             "would remove the random field); drop sector")
        if self.rim == "slip":
            raise ValueError("rim = 'slip' needs the full annulus: a sliding rim collapses "
                             "into a fold, which no cyclic sector can hold; drop sector")

    # -- dynamics ----------------------------------------------------------------------
    protocol: str = _key(
        "static", "dynamics", "'static' (quasi-static path) or 'dynamic' (docs/dynamics.md)",
        "``\"static\"`` (quasi-static path following) or ``\"dynamic\"`` (implicit dynamics "
        "with the rim ramped over ``ramp_time``, docs/dynamics.md).  The other keys of this "
        "group act only on ``\"dynamic\"``.", flag=str, id_default="static")
    density: float = _key(1000.0, "dynamics", "mass density (kg/m^3), dynamic protocol",
                          "Mass density (kg/m^3; the paper's 1000).", flag=float,
                          id_default=1000.0)
    ramp_time: float = _key(
        20.0, "dynamics", "ramp time T of the rim (s), dynamic protocol",
        "Duration T (s) of the smooth-step ramp of the rim to ``delta_max`` (paper: 20 s for "
        "thick sheets, 80 s for the thinnest).", flag=float, id_default=20.0)
    damping: float = _key(
        5.0, "dynamics", "mass-proportional damping c (1/s), dynamic protocol",
        "Mass-proportional damping rate c (1/s); 5 by default: about critical for the "
        "wrinkle modes selected at the default thickness (docs/dynamics.md).", flag=float,
        id_default=5.0)
    scheme: str = _key(
        "backward_euler", "dynamics",
        "'backward_euler' or 'average_acceleration', dynamic protocol",
        "``\"backward_euler\"`` (dissipative, default) or ``\"average_acceleration\"``.",
        flag=str, id_default="backward_euler")
    time_step: float = _key(0.01, "dynamics", "first time step (s)", id_default=0.01)
    max_time_step: float = _key(
        0.2, "dynamics", "largest time step (s)",
        "Largest time step (s); steps halve on rejection, double when easy.", id_default=0.2)
    min_time_step: float = _key(1e-6, "dynamics", "smallest time step (s)", id_default=1e-06)
    step_tolerance: float = _key(
        0.0, "dynamics", "local error per time step, 0 = off (docs/dynamics.md)",
        "Local error control of the time step: the largest error estimate of a step relative "
        "to its motion (mass norm, docs/dynamics.md \"Error-controlled time step\"); 0 turns "
        "it off (steps then only halve and double).", flag=float)
    inplane_inertia: bool = _key(
        False, "dynamics", "give the membrane its mass too",
        "Give the membrane its mass too (slower; off by default, docs/dynamics.md).",
        id_default=False)
    carry_factorization: bool = _key(
        True, "dynamics", "reuse a time step's factorization in the next step of equal length",
        "Carry the factorization of a time step's Hessian into the next step when that step "
        "has the same length: fewer factorizations, states within the solver tolerance "
        "(docs/dynamics.md).  False factorizes at the first iteration of every step.")
    dynamic_until: float = _key(
        1.0, "dynamics", "hybrid: dynamics up to this Delta, then quasi-static",
        "Hybrid protocol: dynamics until Delta reaches this value, then quasi-static path "
        "following to ``delta_max``; the default 1 exceeds any ``delta_max`` (fully "
        "dynamic).", flag=float, id_default=1.0)
    end_delta: float = _key(
        1.0, "dynamics", "dynamic: end the run at this Delta of the unchanged ramp",
        "Dynamic protocol: the run ends when Delta reaches this value, on the unchanged ramp "
        "``delta_max s(t / ramp_time)`` (so a run to ``end_delta`` is the first part of the "
        "run to ``delta_max``); the default 1 exceeds any ``delta_max`` (the ramp's end).",
        flag=float, id_default=1.0)
    output_every: int = _key(
        10, "dynamics", "full measurements and a frame every this many time steps",
        "Full measurements and a ParaView frame every this many time steps (and at the end).",
        id_default=10)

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
            raise ValueError("need 0 < min_time_step <= time_step <= max_time_step, got "
                             f"{self.min_time_step:g}, {self.time_step:g}, "
                             f"{self.max_time_step:g}")
        if not 0 <= self.step_tolerance < 1:
            raise ValueError(
                f"step_tolerance must be in [0, 1) (0: off), got {self.step_tolerance}")
        if self.dynamic_until <= 0:
            raise ValueError(f"dynamic_until must be > 0, got {self.dynamic_until}")
        if self.end_delta <= 0:
            raise ValueError(f"end_delta must be > 0, got {self.end_delta}")
        if self.end_delta < self.delta_max and (
                self.protocol != "dynamic" or self.dynamic_until < self.delta_max):
            raise ValueError(f"end_delta = {self.end_delta:g} < delta_max = "
                             f"{self.delta_max:g} ends a fully dynamic run early; with the "
                             "static protocol or a hybrid (dynamic_until) lower delta_max")
        if self.output_every < 1:
            raise ValueError(f"output_every must be >= 1, got {self.output_every}")

    # -- kinematics --------------------------------------------------------------------
    kinematics: str = _key(
        "fvk", "kinematics", "'fvk' or 'exact' (geometrically exact, docs/exact.md)",
        "``\"fvk\"`` (default) or ``\"exact\"``: geometrically exact strains and curvatures "
        "on three Argyris components (:mod:`annulus.scenes.exact_sheet`, docs/exact.md).  "
        "Exact mode runs the inner-Lamé problem (static or dynamic) with every rim, "
        "imperfection and ``noise``, ``bending = \"argyris\"`` and the default "
        "``membrane_order``; the ``lame`` problem is FvK only.", flag=str, id_default="fvk")

    def _check_kinematics(self) -> None:
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {list(KINEMATICS)}, got "
                             f"{self.kinematics!r}")
        if self.kinematics == "fvk":
            return
        if self.bending != "argyris":
            raise ValueError(f"kinematics = 'exact' puts all three displacement components in "
                             f"Argyris elements, so bending = {self.bending!r} (an FvK "
                             "deflection element) does not apply: give bending = 'argyris' "
                             "or leave bending out")
        if self.membrane_order != 3:
            raise ValueError(f"kinematics = 'exact' has no FvK membrane space, so "
                             f"membrane_order = {self.membrane_order} does not apply: leave "
                             "membrane_order out")

    def __post_init__(self) -> None:
        self._check_sheet()
        self._check_path()
        self._check_imperfection()
        self._check_mesh()
        self._check_problem()
        self._check_dynamics()
        self._check_kinematics()
        self._check_sector()

    @property
    def imposed_mode(self) -> int | None:
        """The mode of a ``"mode M"`` or ``"eigen M"`` imperfection, else None."""
        return imposed_mode(self.imperfection)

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


@dataclass(frozen=True)
class SceneKey:
    """One scene key and its metadata, as :func:`scene_keys` lists them.

    Attributes
    ----------
    name : str
        The key (a :class:`Scene` field, a TOML key, ``--name-with-dashes`` as a flag).
    type : str
        Its type, as annotated (``"float"``, ``"int | None"``, ...).
    default : object
        Its default in :class:`Scene`.
    help : str
        One line, the ``annulus run --help`` text of a flag.
    doc : str
        The reference description (:func:`key_table`, :class:`Scene`'s docstring).
    group : str
        Its concern, a key of :data:`GROUPS`.
    flag : type or None
        The type ``annulus run`` parses the flag's value as, None if the key is no flag.
    id_default : object
        The value a case id is taken relative to (``annulus sweep``), frozen so that
        changing a default changes no id; :data:`NO_ID_DEFAULT` for a key without one.
    """

    name: str
    type: str
    default: object
    help: str
    doc: str
    group: str
    flag: type | None
    id_default: object


def scene_keys() -> tuple[SceneKey, ...]:
    """Every scene key with its metadata, in the order of the :class:`Scene` fields."""
    return tuple(SceneKey(f.name, str(f.type), f.default, f.metadata["help"], f.metadata["doc"],
                          f.metadata["group"], f.metadata["flag"], f.metadata["id_default"])
                 for f in fields(Scene))


def run_flags() -> dict[str, tuple[type, str]]:
    """The ``annulus run`` flags, ``{key: (type, help text)}``, grouped as :data:`GROUPS`."""
    keys = sorted((k for k in scene_keys() if k.flag is not None),
                  key=lambda k: list(GROUPS).index(k.group))
    return {k.name: (k.flag, k.help) for k in keys}


def id_defaults() -> dict:
    """The frozen values case ids are taken relative to (``annulus sweep``), by key.

    A key without one (:data:`NO_ID_DEFAULT`) is compared with its own default instead.
    """
    return {k.name: copy.deepcopy(k.id_default) for k in scene_keys()
            if k.id_default is not NO_ID_DEFAULT}


def key_table() -> str:
    """The scene keys as markdown: one table per group of :data:`GROUPS`."""
    keys = scene_keys()
    out = []
    for group, what in GROUPS.items():
        out += [f"### {group.capitalize()}: {what}", "",
                "| key | type | default | flag | meaning |", "| --- | --- | --- | --- | --- |"]
        for k in keys:
            if k.group == group:
                flag = f"`--{k.name.replace('_', '-')}`" if k.flag else ""
                text = _markdown(" ".join(k.doc.split())).replace("|", "\\|")
                out.append(f"| `{k.name}` | {k.type} | `{_toml(k.default)}` | {flag} | "
                           f"{text} |")
        out.append("")
    return "\n".join(out)


def _markdown(text: str) -> str:
    """A docstring's reStructuredText literals and roles (``x``, :mod:`x`) as markdown code."""
    return re.sub(r":\w+:`~?([^`]+)`", r"`\1`", text).replace("``", "`")


def _toml(value) -> str:
    """``value`` as written in a scene file (a key left out stands for None)."""
    if value is None:
        return "(off)"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return f"[{', '.join(str(v) for v in value)}]"
    return repr(value)


def _parameters() -> str:
    lines = ["", "    Parameters", "    ----------"]
    for k in scene_keys():
        lines.append(f"    {k.name} : {k.type}")
        lines += textwrap.wrap(k.doc, 84, initial_indent=" " * 8, subsequent_indent=" " * 8)
    return "\n".join(lines) + "\n"


Scene.__doc__ += _parameters()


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
    check_known(table)
    typed = {key: _typed(key, value) for key, value in table.items()}
    mesh_given = sorted({"n_r", "n_theta"} & set(given))
    # A sector of a scene without a mode is refused by Scene itself, with its reason.
    chosen = (given.get("sector") is not None and not mesh_given
              and "elements_per_wavelength" not in given
              and imposed_mode(typed["imperfection"]) is not None)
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


def check_known(table: dict) -> None:
    """Raise ValueError naming each key of ``table`` that is no scene key, and its nearest key.

    The keys are listed in docs/scene_keys.md.
    """
    known = [f.name for f in fields(Scene)]
    unknown = sorted(set(table) - set(known))
    if not unknown:
        return
    named = []
    for key in unknown:
        near = difflib.get_close_matches(key, known, n=1)
        named.append(f"{key!r} (did you mean {near[0]!r}?)" if near else repr(key))
    raise ValueError(f"unknown scene keys: {', '.join(named)}; docs/scene_keys.md lists every "
                     "scene key")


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
