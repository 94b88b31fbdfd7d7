"""The 3-D cone-triangle surface as a triangle mesh (Fig. 1d, Fig. 3 left)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from scipy.spatial import cKDTree

from model import _validate as v
from model.cone import cone
from model.geometry import flat_geometry

if TYPE_CHECKING:
    import meshio

__all__ = ["ConeTriangleSurface", "surface"]


@dataclass(frozen=True)
class ConeTriangleSurface:
    """Triangulated cone-triangle surface and its flat pre-image.

    Attributes
    ----------
    delta, w, m : float, float, int
        Parameters of the construction.
    points : ndarray, shape (N, 3)
        Deformed vertex positions (the cylinder axis is ``z``).
    flat_points : ndarray, shape (N, 2)
        The same vertices in the flat layout; ``points[i]`` is the image of ``flat_points[i]``.
    triangles : ndarray, shape (M, 3)
        Vertex indices, counter-clockwise in the flat layout.
    labels : ndarray, shape (M,)
        ``TRIANGLE`` (0) for cells of a flat facet, ``CONE`` (1) for cells of a cone sector.
    part : ndarray, shape (M,)
        Index ``0 .. 2m-1`` of the facet or cone the cell belongs to. Cone ``j`` sits at inner
        vertex ``j``, between facets ``j-1`` and ``j``.
    inner : ndarray, shape (2m,)
        Indices of the inner zigzag vertices, in angular order.
    rim : ndarray, shape (2m*resolution + 1,)
        Indices of the outer rim polyline in angular order, closed (last = first).
    """

    TRIANGLE: ClassVar[int] = 0
    CONE: ClassVar[int] = 1

    delta: float
    w: float
    m: int
    points: np.ndarray
    flat_points: np.ndarray
    triangles: np.ndarray
    labels: np.ndarray
    part: np.ndarray
    inner: np.ndarray
    rim: np.ndarray

    def to_meshio(self) -> meshio.Mesh:
        """Return a :class:`meshio.Mesh` with cell data ``label`` and ``part``."""
        import meshio

        return meshio.Mesh(
            self.points,
            [("triangle", self.triangles)],
            cell_data={"label": [self.labels], "part": [self.part]},
        )

    def write(self, path: str | Path) -> None:
        """Write the mesh with :func:`meshio.write`; the format follows the file suffix."""
        self.to_meshio().write(path)


def _triangle_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric grid (a, b) with n segments per edge and its cells, for V0 + a e1 + b e2."""
    ij = [(i, j) for j in range(n + 1) for i in range(n + 1 - j)]
    index = {p: k for k, p in enumerate(ij)}
    cells = []
    for j in range(n):
        for i in range(n - j):
            cells.append((index[i, j], index[i + 1, j], index[i, j + 1]))
            if i + j + 1 < n:
                cells.append((index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]))
    return np.array(ij, dtype=float) / n, np.array(cells, dtype=np.int64)


def _sector_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Polar grid (s, u) on [0,1]x[0,1]: the apex, then rings k = 1..n of n+1 nodes each."""
    su = [(0.0, 0.0)] + [(k / n, q / n) for k in range(1, n + 1) for q in range(n + 1)]

    def node(k: int, q: int) -> int:
        return 0 if k == 0 else 1 + (k - 1) * (n + 1) + q

    cells = [(0, node(1, q), node(1, q + 1)) for q in range(n)]
    for k in range(1, n):
        for q in range(n):
            a, b = node(k, q), node(k, q + 1)
            c, d = node(k + 1, q), node(k + 1, q + 1)
            cells += [(a, c, d), (a, d, b)]
    return np.array(su), np.array(cells, dtype=np.int64)


def surface(delta: float, w: float, m: int, resolution: int = 8) -> ConeTriangleSurface:
    r"""Build the 3-D cone-triangle surface.

    Each flat triangle (base on the inscribed :math:`2m`-gon, height ``w``) is moved rigidly:
    rotated about its mid-line by :math:`\pm\alpha_{\rm in}` (alternating) and translated
    radially so that its base vertices land on the cylinder of radius :math:`\cos\alpha_{\rm in}
    = 1-\Delta` (Eq. alphaIn); the mid-line stays horizontal. Each flat sector (radius
    :math:`R_f`, angle :math:`\phi_f`) is mapped isometrically onto the circular cone of
    :func:`model.cone` with ``scallop=False``: apex at the shared inner vertex, generators of
    length :math:`R_f`, flat polar angle :math:`\varphi` sent to the azimuth
    :math:`\varphi/\sin\beta` about the cone axis. The cone axis lies in the vertical mirror plane
    through the vertex; of the two axes compatible with the two bounding edges the one that
    raises the arc's crest on the same side as the vertex is taken, continuing the ridge (or
    valley) formed by the two triangles.

    Triangles are congruent to their flat shapes to round-off; cone cells are chords of the
    isometric cone, so lengths along the arcs match to :math:`O(\text{resolution}^{-2})`.

    Parameters
    ----------
    delta : float
        Contraction, :math:`0\le\Delta\le1`.
    w : float
        Annulus width.
    m : int
        Wavenumber ``>= m_min(w)``.
    resolution : int, optional
        Segments along every triangle edge, cone generator and cone arc (>= 1).

    Returns
    -------
    ConeTriangleSurface
    """
    n = v.integer("resolution", resolution, 1)
    d = float(v.contraction(delta))
    if np.ndim(delta) != 0:
        raise ValueError("surface builds one configuration: delta must be a scalar")
    g = flat_geometry(w, m)
    c = cone(d, g.w, g.m, scallop=False)
    cos_a = 1.0 - d
    sin_a = np.sqrt(max(0.0, 1.0 - cos_a**2))
    half = np.pi / (2 * g.m)
    ez = np.array([0.0, 0.0, 1.0])

    def radial(theta: float) -> np.ndarray:
        return np.array([np.cos(theta), np.sin(theta), 0.0])

    def tangent(theta: float) -> np.ndarray:
        return np.array([-np.sin(theta), np.cos(theta), 0.0])

    # Inner vertex j at angle j*pi/m, alternately raised and lowered by (h/2) sin(alpha).
    n_parts = 2 * g.m
    theta_v = np.arange(n_parts) * np.pi / g.m
    z_v = 0.5 * g.h * sin_a * (-1.0) ** np.arange(n_parts)
    apex_r3 = g.apothem * cos_a + g.w

    def vertex3(j: int) -> np.ndarray:
        return cos_a * radial(theta_v[j % n_parts]) + z_v[j % n_parts] * ez

    def apex3(k: int) -> np.ndarray:
        return apex_r3 * radial(theta_v[k] + half)

    tri_ab, tri_cells = _triangle_grid(n)
    sec_su, sec_cells = _sector_grid(n)
    flat_chunks, chunks, cell_chunks, labels, part = [], [], [], [], []
    offset = 0

    def add(flat: np.ndarray, pts: np.ndarray, cells: np.ndarray, label: int, k: int) -> None:
        nonlocal offset
        flat_chunks.append(flat)
        chunks.append(pts)
        cell_chunks.append(cells + offset)
        labels.append(np.full(len(cells), label))
        part.append(np.full(len(cells), k))
        offset += len(pts)

    for k in range(n_parts):
        # Triangle k: V0 = inner vertex k, V1 = inner vertex k+1, V2 = apex. The map is affine,
        # hence the same barycentrics place a node in both layouts.
        f0 = radial(theta_v[k])[:2]
        f1 = radial(theta_v[k] + 2 * half)[:2]
        f2 = (g.apothem + g.w) * radial(theta_v[k] + half)[:2]
        p0, p1, p2 = vertex3(k), vertex3(k + 1), apex3(k)
        a, b = tri_ab[:, :1], tri_ab[:, 1:]
        add(
            f0 + a * (f1 - f0) + b * (f2 - f0),
            p0 + a * (p1 - p0) + b * (p2 - p0),
            tri_cells,
            ConeTriangleSurface.TRIANGLE,
            k,
        )

    sin_b, cos_b = np.sin(c.beta), np.cos(c.beta)
    for j in range(n_parts):
        V = vertex3(j)
        e_r, e_t = radial(theta_v[j]), tangent(theta_v[j])
        v_plus = apex3(j) - V  # edge shared with facet j, on the +e_t side of the mirror plane
        P, Z = v_plus @ e_r, v_plus @ ez
        theta0 = np.arctan2(Z, P)
        spread = np.arccos(np.clip(g.R_f * cos_b / np.hypot(P, Z), -1.0, 1.0))
        half_c = 0.5 * c.phi_c
        best = None
        for th in (theta0 + spread, theta0 - spread):
            axis = np.cos(th) * e_r + np.sin(th) * ez
            # b is fixed up to sign by orthogonality; the sign must reproduce the bounding edge,
            # which a normalised residual of v_plus gets wrong once phi_c > pi.
            for b_dir in (np.cross(e_t, axis), np.cross(axis, e_t)):
                edge = g.R_f * (
                    cos_b * axis + sin_b * (np.cos(half_c) * b_dir + np.sin(half_c) * e_t)
                )
                if np.linalg.norm(edge - v_plus) > 1e-9 * g.R_f:
                    continue
                crest_z = (V + g.R_f * (cos_b * axis + sin_b * b_dir)) @ ez
                score = crest_z * np.sign(z_v[j])
                if best is None or score > best[0]:
                    best = (score, axis, b_dir)
        _, axis, b_dir = best
        s = sec_su[:, :1] * g.R_f
        phi = (sec_su[:, 1:] - 0.5) * g.phi_f
        psi = phi / sin_b
        flat = e_r[:2] + s * (np.cos(phi) * e_r[:2] + np.sin(phi) * e_t[:2])
        gen = cos_b * axis + sin_b * (np.cos(psi) * b_dir + np.sin(psi) * e_t)
        add(flat, V + s * gen, sec_cells, ConeTriangleSurface.CONE, j)

    flat_all = np.vstack(flat_chunks)
    pts_all = np.vstack(chunks)
    cells = np.vstack(cell_chunks)
    # Shared edges are generated once per neighbour; merge them by their flat positions, which
    # are unambiguous (the flat layout does not overlap itself).
    tol = 1e-9 * (1.0 + g.w)
    root = np.arange(len(flat_all))
    for i, jj in sorted(cKDTree(flat_all).query_pairs(tol)):
        root[jj] = min(root[jj], root[i])
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            break
        root = nxt
    # A merged pair that is apart in 3-D would mean a cone does not meet its triangles.
    gap = np.abs(pts_all - pts_all[root]).max()
    if gap > 1e-9 * (1.0 + g.w):
        raise RuntimeError(f"cone-triangle surface does not close up (gap {gap:.3g})")
    keep, inverse = np.unique(root, return_inverse=True)
    cells = inverse[cells]
    labels_all = np.concatenate(labels)
    part_all = np.concatenate(part)

    fa = flat_all[keep]
    e1, e2 = fa[cells[:, 1]] - fa[cells[:, 0]], fa[cells[:, 2]] - fa[cells[:, 0]]
    flip = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    cells[flip] = cells[flip][:, [0, 2, 1]]

    n_tri = len(tri_ab)
    n_sec = len(sec_su)
    # Triangle k's node with barycentrics (0, 0) is inner vertex k: local index 0 of chunk k.
    inner_raw = np.arange(n_parts) * n_tri
    # Outer ring of cone j: its last n+1 local nodes; drop the duplicated end point per cone.
    ring = np.arange(1 + (n - 1) * (n + 1), n_sec)
    rim_raw = [n_parts * n_tri + j * n_sec + ring[:-1] for j in range(n_parts)]
    rim_raw = np.concatenate(rim_raw + [rim_raw[0][:1]])
    return ConeTriangleSurface(
        delta=d,
        w=g.w,
        m=g.m,
        points=pts_all[keep],
        flat_points=fa,
        triangles=cells,
        labels=labels_all,
        part=part_all,
        inner=inverse[inner_raw],
        rim=inverse[rim_raw],
    )
