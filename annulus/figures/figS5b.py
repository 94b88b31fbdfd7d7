"""SI Fig. 5b: hoop strain around the mid circle over one wavelength, with the height profile.

Sample w = 0.33, t = 1.33e-3, m = 10 at Δ = 0.267 (mode 10 imposed; the one-wavelength
sector shows one trough and one peak, as the paper's panel does).  Red: the hoop strain the
energy sees (FvK's, or Green's in exact kinematics) of each element of the ring just outside
the mid circle, against its reference angle θ; red
dashed: the 3-D bond-length change of the mid circle's node ring.  Blue: the height of the
mid circle.  Vertical lines: cone-triangle boundaries of the model on the mid circle, placed
by the best rotation of the model's mid-circle heights onto the simulated ones.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..observe.measurements import deformed_points, element_rings, strain_field
from .common import (
    ModelOnSheet,
    Size,
    final_state,
    fixed,
    pyplot,
    row,
    run_cases,
    sample_scene,
    write_outputs,
)

W, T, M = 0.33, 1.33e-3, 10


def element_hoop_strain(setup, x: np.ndarray) -> np.ndarray:
    """Area-weighted mean hoop strain of every element: FvK's, or Green's in exact mode.

    The strain the energy sees (:func:`annulus.observe.measurements.strain_field`).
    """
    eps, dx = strain_field(setup, x)
    centroid = setup.mesh.p[:, setup.mesh.t].mean(axis=1)
    theta = np.arctan2(centroid[1], centroid[0])
    e = np.array([-np.sin(theta), np.cos(theta)])
    hoop = np.einsum("ie,ije...,je->e...", e, eps, e)
    return (hoop * dx).sum(axis=1) / dx.sum(axis=1)


def element_name(scene) -> str:
    """The discretization whose strain the figure shows, e.g. ``"Morley + P3 membrane"``."""
    if scene.kinematics == "exact":
        return "Argyris, all three displacement components"
    bending = {"morley": "Morley", "dkt": "DKT", "argyris": "Argyris"}[scene.bending]
    return f"{bending} + P{scene.membrane_order} membrane"


def half_wave_offset(theta: np.ndarray | float, crest: float, period: float) -> np.ndarray:
    """Signed angle of ``theta`` past the nearest height crest or trough, in
    ``[-period/4, period/4)``: its offset from ``crest`` modulo half a wavelength.

    The strain of a ``mode m`` sample repeats every half wavelength (FvK's and the Green
    strain do not change when the sheet is reflected through its plane, and the rotation by
    half a wavelength with that reflection maps the imperfection, the mesh and so the state
    onto themselves), so each strain extremum occurs twice, beside the crest and beside the
    trough, with values equal to round-off.  Which of the two ``argmax`` picks changes from
    run to run; the offset from the nearest crest or trough does not.
    """
    half = period / 2
    return (np.asarray(theta) - crest + half / 2) % half - half / 2


def cases(size: Size) -> list[dict]:
    """The figure's one run."""
    return [sample_scene(W, T, M, size)]


def make(out: Path, size: Size) -> dict:
    """Run (or reuse) the sample and draw SI Fig. 5b into ``out``."""
    (record,) = run_cases(cases(size), out)
    last = record["steps"][-1]
    setup, x = final_state(record)
    j = setup.scene.n_r // 2
    nodes = setup.ring(j)
    X = setup.mesh.p[:, nodes]
    P = deformed_points(setup, x)[:, nodes]
    theta_nodes = np.mod(np.arctan2(X[1], X[0]), 2 * np.pi)
    order = np.argsort(theta_nodes)
    theta_nodes, X, P = theta_nodes[order], X[:, order], P[:, order]
    # Bonds of the open sector ring (the closing bond crosses the cut).
    bond = (np.linalg.norm(np.diff(P, axis=1), axis=0)
            / np.linalg.norm(np.diff(X, axis=1), axis=0) - 1.0)
    theta_bond = 0.5 * (theta_nodes[1:] + theta_nodes[:-1])
    ring = element_rings(setup) == j
    centroid = setup.mesh.p[:, setup.mesh.t[:, ring]].mean(axis=1)
    theta_el = np.mod(np.arctan2(centroid[1], centroid[0]), 2 * np.pi)
    hoop = element_hoop_strain(setup, x)[ring]
    k = np.argsort(theta_el)
    theta_el, hoop = theta_el[k], hoop[k]
    on_sheet = ModelOnSheet(last["delta"], W, last["m"])
    dense = np.linspace(0.0, 2 * np.pi / M, 721)
    r_mid = 1 + W / 2
    circle = r_mid * np.stack([np.cos(dense), np.sin(dense)])
    z_dense = np.interp(dense, theta_nodes, P[2], period=2 * np.pi / M)
    fit = on_sheet.best_rotation(circle, z_dense)
    _, label = on_sheet.heights(circle, fit["phi"])
    change = np.flatnonzero((label[1:] != label[:-1]) & (label[1:] >= 0) & (label[:-1] >= 0))
    boundaries = (0.5 * (dense[change] + dense[change + 1])).tolist()
    strain = "Green" if setup.scene.kinematics == "exact" else "FvK"
    plt = pyplot()
    fig, (ax, ax_bond) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True,
                                      height_ratios=(2, 1))
    ax.plot(np.degrees(theta_el), hoop, "-", color="C3", lw=1.2, label=f"{strain} hoop strain")
    ax_bond.plot(np.degrees(theta_bond), bond, "--", color="C3", lw=0.8)
    ax_bond.set(xlabel="reference angle θ (deg)", ylabel="bond-length strain")
    for b in boundaries:
        ax.axvline(np.degrees(b), color="k", lw=1)
        ax_bond.axvline(np.degrees(b), color="k", lw=1)
    ax.set(ylabel=rf"$\epsilon_{{\theta\theta}}$ ({strain})")
    twin = ax.twinx()
    # Close the wavelength: the node on the second cut is the first node's image.
    twin.plot(np.degrees(np.r_[theta_nodes, 2 * np.pi / M]), np.r_[P[2], P[2][0]], color="C0",
              alpha=0.5, lw=2)
    twin.set_ylabel("height (m)", color="C0")
    ax.set_title(f"mid circle, w = {W:g}, t = {T:g}, m = {last['m']}, Δ = {last['delta']:.3g}")
    fig.tight_layout()
    # Element-to-element oscillation: the paper sees a period of two elements near crests.
    zigzag = float(np.abs(np.diff(hoop, 2)).max() / max(np.ptp(hoop), 1e-300))
    period = 2 * np.pi / M
    crest = theta_nodes[np.argmax(P[2])]
    extrema = {key: float(half_wave_offset(theta_el[k], crest, period))
               for key, k in (("max", np.argmax(hoop)), ("min", np.argmin(hoop)))}
    # How exactly the strain repeats every half wavelength (the two element halves of the
    # sorted ring): the symmetry half_wave_offset relies on.
    halves = hoop.reshape(2, -1)
    asymmetry = float(np.abs(halves[0] - halves[1]).max() / max(np.ptp(hoop), 1e-300))
    comparison = [
        row(f"mean {strain} hoop strain on the mid circle", "compressive, bending-strain sized",
            float(hoop.mean()), "area weights equal within the ring"),
        row("strain extrema (offset from the nearest height crest or trough)",
            "at peaks and troughs",
            f"max {np.degrees(extrema['max']):+.1f}°, min {np.degrees(extrema['min']):+.1f}°",
            f"wavelength {np.degrees(period):.0f}°; the strain repeats every half wavelength "
            f"(to {asymmetry:.1e} of its range), so each extremum is beside both"),
        row("two-element oscillation (max |second difference| / range)", "strong near extrema",
            zigzag, f"{element_name(setup.scene)}; the paper's S4R shells oscillate"),
        row("cone-triangle boundaries per wavelength", "4 (two triangles, two cones; two drawn)",
            len(boundaries),
            f"model rotated by {fixed(fit['phi'])} rad (RMS height difference {fit['rms']:.2e})"),
        row("mean bond-length strain", "not given", float(bond.mean()),
            f"3-D length change of the mid node ring, for comparison with the {strain} mean"),
    ]
    data = {"w": W, "t": T, "m": last["m"], "delta": last["delta"],
            "mean_hoop": float(hoop.mean()),
            "theta_element": theta_el.tolist(), "hoop_strain": hoop.tolist(),
            "theta_bond": theta_bond.tolist(), "bond_strain": bond.tolist(),
            "theta_node": theta_nodes.tolist(), "height": P[2].tolist(),
            "boundaries": boundaries, "rotation": fit, "extrema": extrema,
            "half_wave_asymmetry": asymmetry,
            "folder": record["folder"]}
    return write_outputs(out, "S5b", "hoop strain around the mid circle", fig, data,
                         comparison, size, [record])
