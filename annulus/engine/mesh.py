"""Structured triangle meshes: rectangles for validation, polar grids for the annulus.

Each quad cell of a tensor grid is cut into two triangles along one diagonal,
and the diagonal alternates in a checkerboard, so the mesh has no preferred
direction of twist (a grid with all diagonals parallel biases wrinkles to lean).
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri


def _checkerboard_triangles(n_a: int, n_b: int, n_a_nodes: int, wrap_a: bool) -> np.ndarray:
    """Triangles of an ``n_a x n_b`` quad grid; node ``(i, j)`` has index ``j n_a_nodes + i``."""
    i, j = np.meshgrid(np.arange(n_a), np.arange(n_b), indexing="ij")
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % n_a_nodes if wrap_a else i + 1
    n00, n10 = j * n_a_nodes + i, j * n_a_nodes + i1
    n01, n11 = (j + 1) * n_a_nodes + i, (j + 1) * n_a_nodes + i1
    even = (i + j) % 2 == 0
    first = np.where(even, [n00, n10, n11], [n00, n10, n01])
    second = np.where(even, [n00, n11, n01], [n10, n11, n01])
    return np.hstack([first, second])


def graded(n: int, grading: float, ends: str) -> np.ndarray:
    """``n + 1`` points on [0, 1], uniform for ``grading = 0``.

    Parameters
    ----------
    n : int
        Number of intervals.
    grading : float
        In [0, 1): blend factor toward a clustered distribution.
    ends : {"low", "both"}
        Cluster toward 0 only (``s^2`` law) or toward both ends (cosine law).
    """
    if not 0.0 <= grading < 1.0:
        raise ValueError(f"grading must lie in [0, 1), got {grading}")
    s = np.linspace(0.0, 1.0, n + 1)
    clustered = s**2 if ends == "low" else 0.5 * (1.0 - np.cos(np.pi * s))
    return (1.0 - grading) * s + grading * clustered


def rectangle(length: float, width: float, nx: int, ny: int, grading: float = 0.0) -> MeshTri:
    """Rectangle ``[0, length] x [0, width]`` with ``2 nx ny`` triangles.

    ``grading`` clusters the rows toward the two long edges ``y = 0`` and
    ``y = width``, where free-edge boundary layers live.
    """
    x = np.linspace(0.0, length, nx + 1)
    y = width * graded(ny, grading, "both")
    X, Y = np.meshgrid(x, y, indexing="xy")
    points = np.vstack([X.ravel(), Y.ravel()])
    return MeshTri(points, _checkerboard_triangles(nx, ny, nx + 1, wrap_a=False))


def annulus(
    width: float,
    n_r: int,
    n_theta: int,
    grading: float = 0.0,
    sector: float | None = None,
) -> MeshTri:
    """Polar mesh of the annulus ``1 <= r <= 1 + width``, or of a sector of it.

    Parameters
    ----------
    width : float
        Annulus width ``w`` (inner radius 1).
    n_r : int
        Element rows across the width.
    n_theta : int
        Element columns around the circle (or across the sector).
    grading : float
        In [0, 1): clusters rows toward the inner rim, where curvature concentrates.
    sector : float, optional
        Opening angle ``Theta`` in radians of a sector ``0 <= theta <= Theta``.  The
        nodes on the cut ``theta = Theta`` are those of ``theta = 0`` rotated by
        ``Theta``, node for node, so that periodic ties can join them.

    Returns
    -------
    skfem.MeshTri
        Nodes are numbered ring by ring from the inner rim outward.
    """
    if width <= 0.0 or n_r < 1 or n_theta < 3 - (sector is not None) * 2:
        raise ValueError("annulus mesh needs width > 0, n_r >= 1 and enough columns")
    radii = 1.0 + width * graded(n_r, grading, "low")
    wrap = sector is None
    n_nodes_theta = n_theta if wrap else n_theta + 1
    theta = np.linspace(0.0, 2 * np.pi if wrap else sector, n_theta + 1)[:n_nodes_theta]
    R, TH = np.meshgrid(radii, theta, indexing="ij")
    points = np.vstack([(R * np.cos(TH)).ravel(), (R * np.sin(TH)).ravel()])
    return MeshTri(points, _checkerboard_triangles(n_theta, n_r, n_nodes_theta, wrap_a=wrap))
