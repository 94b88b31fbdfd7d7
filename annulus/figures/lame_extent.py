"""The Lamé wrinkled-zone extent against tau (Davidovitch et al., PNAS 2011).

An annulus of width w = 1 under the rim tensions ``T_in = tau T_out`` (``T_out = 1 N/m``,
``annulus.scenes.lame``) wrinkles radially beyond ``tau_c = 2 R**2 / (1 + R**2)``.  The
outer radius ``L`` of the wrinkled zone (where the ring-averaged hoop stress turns tensile,
``annulus.observe.wrinkled_zone``) is compared with the Lamé prediction (near threshold)
and the tension-field prediction (far from threshold, infinite bendability) of
``model.lame``, for two thicknesses: the thinner, more bendable sheet should lie closer to
the tension field.  The wavenumbers are imposed (one-wavelength sectors), not selected.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import model

from .common import Size, pyplot, row, run_cases, write_outputs

W, TAU_MAX = 1.0, 1.9
#: (thickness, imposed wavenumber): the bendability T_out R_in^2 / B is 1.0e4 and 6.4e5.
SHEETS = ((1e-3, 16), (2.5e-4, 24))


def cases(size: Size) -> list[dict]:
    """One path in tau per sheet, one wavelength each."""
    n = size.elements_per_wavelength
    return [{"problem": "lame", "w": W, "t": t, "tension_in": TAU_MAX, "tension_out": 1.0,
             "imperfection": f"mode {m}", "amplitude": 0.1, "sector": 1,
             "n_theta": n * m, "n_r": max(4, round(n * W)), "first_step": size.max_step,
             "max_step": size.max_step, "kinematics": size.kinematics} for t, m in SHEETS]


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) the paths and draw the extent against tau into ``out``."""
    records = run_cases(cases(size), out)
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    tau = np.linspace(model.lame.threshold(W), TAU_MAX, 100)
    ax.plot(tau, model.lame.extent_lame(tau, W), "k--", label="Lamé (near threshold)")
    ax.plot(tau, model.lame.extent_tension_field(tau, W), "k-", label="tension field")
    series, comparison = [], []
    for (t, m), record in zip(SHEETS, records, strict=True):
        steps = record["steps"]
        taus = [s["tau"] for s in steps]
        extents = [s["wrinkled_extent"] for s in steps]
        ax.plot(taus, extents, "o", ms=3, label=f"t = {t:g} (m = {m})")
        last = steps[-1]
        series.append({"t": t, "m": m, "tau": taus, "extent": extents})
        comparison.append(row(
            f"L at tau = {last['tau']:.3g}, t = {t:g}",
            f"between Lamé {last['extent_lame']:.4f} and tension field "
            f"{last['extent_tension_field']:.4f}", float(last["wrinkled_extent"]),
            "Davidovitch et al. 2011: Lamé near threshold, tension field as bendability "
            "grows; m imposed"))
    ax.axvline(model.lame.threshold(W), color="0.6", lw=0.8)
    ax.set(xlabel=r"$\tau = T_{in}/T_{out}$", ylabel="wrinkled-zone outer radius $L$",
           title=f"Lamé problem, w = {W:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return write_outputs(out, "lame-extent", "Lamé wrinkled-zone extent against tau", fig,
                         {"w": W, "tau_c": model.lame.threshold(W), "series": series},
                         comparison, size, records)
