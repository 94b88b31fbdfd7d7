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
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..observe.measurements import deformed_points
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


def _fit(x: np.ndarray, y: np.ndarray) -> dict:
    """log-log line (slope, error) and the slope-1 prefactor exp(mean log(y/x)) (error)."""
    loglog = line_fit(np.log(x), np.log(y))
    log_ratio = np.log(y / x)
    prefactor = float(np.exp(log_ratio.mean()))
    err = float(prefactor * log_ratio.std(ddof=1) / np.sqrt(x.size))
    return {"slope": loglog["slope"], "slope_err": loglog["slope_err"],
            "prefactor": prefactor, "prefactor_err": err,
            "prefactor_free_slope": float(np.exp(loglog["intercept"]))}


def make(out: Path, size: Size) -> dict:
    """Run the samples and draw Fig. 4b into ``out``."""
    records = run_cases(cases(size), out)
    samples = []
    for record in records:
        p, last = record["params"], record["steps"][-1]
        samples.append({"w": p["w"], "t": p["t"], "m": last["m"],
                        "m_imposed": int(p["imperfection"].split()[1]),
                        "delta": last["delta"],
                        "x": (last["m"] * p["t"] / (1 + p["w"])) ** 2,
                        "y": abs(last["bond_strain_theta_outer"]),
                        "y_fvk": abs(last["strain_theta_outer"]),
                        "sign_bond": float(np.sign(last["bond_strain_theta_outer"])),
                        "sign_fvk": float(np.sign(last["strain_theta_outer"])),
                        **ring_measures(record), "folder": record["folder"]})
    x = np.array([s["x"] for s in samples])
    # The strain the energy sees: FvK's hoop strain, or the Green strain in exact mode.
    own = "Green hoop strain" if size.kinematics == "exact" else "FvK hoop strain"
    fits = {"bond": _fit(x, np.array([s["y"] for s in samples])),
            "fvk": _fit(x, np.array([s["y_fvk"] for s in samples]))}
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    xs = np.geomspace(x.min() / 1.5, x.max() * 1.5, 20)
    for key, marker, label in (("y", "o", "bond length (paper's measure)"),
                               ("y_fvk", "s", own)):
        fit = fits["bond" if key == "y" else "fvk"]
        (dots,) = ax.loglog(x, [s[key] for s in samples], marker, mfc="none", label=label)
        ax.loglog(xs, fit["prefactor"] * xs, "-", color=dots.get_color(), lw=0.8,
                  label=f"  slope-1 fit: {fit['prefactor']:.3g} x (free slope "
                        f"{fit['slope']:.2f} ± {fit['slope_err']:.2f})")
    compressed = [s["sign_fvk"] < 0 for s in samples]
    ax.loglog(x[compressed], [s["y_fvk"] for s, c in zip(samples, compressed, strict=True) if c],
              "s", color="C1", label=f"  {own}, compressed (filled)")
    ax.loglog(xs, PAPER_PREFACTOR * xs, "k-", lw=1.5, label="paper: 0.24 x")
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel(r"$m^2 t^2/(1+w)^2$")
    ax.set_ylabel(r"$|\epsilon_{\theta\theta}^{\rm resid}|$")
    ax.set_title(f"Residual hoop strain at the outer rim, Δ = {samples[0]['delta']:.3g}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    bond, fvk = fits["bond"], fits["fvk"]
    positive = sum(s["sign_bond"] > 0 for s in samples)
    comparison = [
        row("slope (bond length)", 1.0, f"{bond['slope']:.3g} ± {bond['slope_err']:.2g}",
            "log-log least squares over all samples"),
        row("prefactor (bond length)", PAPER_PREFACTOR,
            f"{bond['prefactor']:.3g} ± {bond['prefactor_err']:.2g}",
            f"slope fixed to 1; {positive} of {len(samples)} bond strains are positive "
            "(stretched), against the paper's compressed rim" + (
                "" if size.kinematics == "exact" else ": FvK keeps only the leading in-plane "
                "terms, so a 3-D bond length is not what it holds small")),
        row(f"slope ({own})", 1.0, f"{fvk['slope']:.3g} ± {fvk['slope_err']:.2g}",
            "the strain the energy sees" if size.resolves_energy else coarse_note(size),
            resolved=size.resolves_energy),
        row(f"prefactor ({own})", PAPER_PREFACTOR,
            f"{fvk['prefactor']:.3g} ± {fvk['prefactor_err']:.2g}",
            f"ratio to the paper {fvk['prefactor'] / PAPER_PREFACTOR:.2f}; m imposed, "
            "one-wavelength sector" if size.resolves_energy else coarse_note(size),
            resolved=size.resolves_energy),
        row("samples", "not stated", len(samples), "paper's (t, w) grid, m in 7..35"),
        row(f"curvature part of a bond-length measure at node spacing {PAPER_SPACING:g}",
            "not given (its largest element ≈ 0.01)",
            f"{min(s['chord_at_paper'] for s in samples):.2g} to "
            f"{max(s['chord_at_paper'] for s in samples):.2g}",
            "−⟨κ²⟩h²/24 of the ring just inside the rim (chord shorter than arc): what the "
            "paper's node measure reads on a ring curved like ours with no strain at all"),
    ]
    data = {"samples": samples, "fit": fits["bond"], "fit_fvk": fits["fvk"],
            "paper_measure": "bond", "y": f"|bond-length hoop strain|, y_fvk: |{own}|"}
    return write_outputs(out, "4b", "residual hoop strain against m²t²/(1+w)²", fig, data,
                         comparison, size)
