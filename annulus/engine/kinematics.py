"""Föppl–von Kármán strain measures, one line each.

Fields are arrays of shape ``(2, ...)`` for vectors and ``(2, 2, ...)`` for
tensors, the trailing axes being elements and quadrature points, as in
``skfem.helpers``.
"""

from __future__ import annotations

import numpy as np
from skfem.helpers import prod, transpose


def sym(A: np.ndarray) -> np.ndarray:
    """Symmetric part ``(A + A^T) / 2``."""
    return 0.5 * (A + transpose(A))


def membrane_strain(grad_u: np.ndarray, grad_w: np.ndarray, grad_w0: np.ndarray) -> np.ndarray:
    """FvK strain ``eps = sym grad u + (grad w (x) grad w - grad w0 (x) grad w0) / 2``."""
    return sym(grad_u) + 0.5 * (prod(grad_w, grad_w) - prod(grad_w0, grad_w0))


def strain_variation(grad_du: np.ndarray, grad_w: np.ndarray, grad_dw: np.ndarray) -> np.ndarray:
    """Directional derivative ``d eps = sym grad du + sym(grad w (x) grad dw)``."""
    return sym(grad_du) + sym(prod(grad_w, grad_dw))


def curvature(hess_w: np.ndarray, hess_w0: np.ndarray) -> np.ndarray:
    """Bending strain ``kappa = grad grad (w - w0)``, measured from the stress-free shape ``w0``."""
    return hess_w - hess_w0
