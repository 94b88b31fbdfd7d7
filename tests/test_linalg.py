"""Backends of :mod:`annulus.engine.linalg`: solution accuracy, inertia, singularity, agreement."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from annulus.engine import linalg

BACKENDS = [
    pytest.param("superlu"),
    *(
        pytest.param(
            name,
            marks=pytest.mark.skipif(
                name not in linalg.available_backends(), reason=f"{name} not installed"
            ),
        )
        for name in ("cholmod", "pardiso")
    ),
]


def laplacian_2d(m: int) -> sp.csc_matrix:
    """Dirichlet 5-point Laplacian on an ``m x m`` grid, ``kron(T, I) + kron(I, T)``."""
    T = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(m, m))
    identity = sp.identity(m)
    return sp.csc_matrix(sp.kron(T, identity) + sp.kron(identity, T))


def laplacian_2d_eigenvalues(m: int) -> np.ndarray:
    """The eigenvalues ``mu_j + mu_k`` of :func:`laplacian_2d`, ``mu_k = 2 - 2 cos(k pi/(m+1))``."""
    mu = 2.0 - 2.0 * np.cos(np.arange(1, m + 1) * np.pi / (m + 1))
    return np.add.outer(mu, mu).ravel()


def random_spd(n: int, seed: int) -> sp.csc_matrix:
    """A random sparse SPD matrix, diagonally dominant, with a diagonal spread over 8 decades.

    The symmetric diagonal scaling mimics the FvK tangent, whose membrane block is
    about ``1e7`` times stiffer than its bending block.
    """
    rng = np.random.default_rng(seed)
    B = sp.random(n, n, density=5.0 / n, random_state=rng, data_rvs=rng.standard_normal)
    S = B + B.T
    M = S + sp.diags(np.asarray(abs(S).sum(axis=1)).ravel() + 1.0)
    D = sp.diags(10.0 ** rng.uniform(-2.0, 2.0, n))
    return sp.csc_matrix(D @ M @ D)


@pytest.mark.parametrize("backend", BACKENDS)
def test_solves_random_spd_system(backend: str) -> None:
    A = random_spd(3000, seed=1)
    b = np.random.default_rng(2).standard_normal(A.shape[0])
    factor = linalg.factorize(A, backend=backend)
    assert factor is not None and factor.backend == backend
    assert factor.negative_pivots == 0
    x = factor.solve(b)
    assert np.linalg.norm(A @ x - b) <= 1e-10 * np.linalg.norm(b)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("gap", [0, 1, 57, 300, 700])
def test_negative_pivots_count_negative_eigenvalues(backend: str, gap: int) -> None:
    m = 40
    eigenvalues = laplacian_2d_eigenvalues(m)
    distinct = np.unique(np.round(eigenvalues, 12))
    # A shift midway between two distinct eigenvalues makes the count unambiguous.
    sigma = 0.5 * (distinct[gap - 1] + distinct[gap]) if gap else 0.5 * distinct[0]
    A = laplacian_2d(m) - sigma * sp.identity(m * m, format="csc")
    factor = linalg.factorize(A, backend=backend)
    assert factor is not None
    assert factor.negative_pivots == np.count_nonzero(eigenvalues < sigma)
    assert factor.negative_pivots >= gap
    b = np.ones(m * m)
    assert np.linalg.norm(A @ factor.solve(b) - b) <= 1e-8 * np.linalg.norm(b)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "A",
    [
        sp.csc_matrix(np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])),
        sp.diags([1.0, 0.0, -2.0], format="csc"),
    ],
    ids=["rank-deficient", "zero-diagonal"],
)
def test_singular_matrix_gives_none(backend: str, A: sp.csc_matrix) -> None:
    assert linalg.factorize(A, backend=backend) is None


def test_backends_agree_with_each_other_and_eigenvalues() -> None:
    if "cholmod" not in linalg.available_backends():
        pytest.skip("scikit-sparse not installed")
    n = 1000
    A = random_spd(n, seed=4)
    A = sp.csc_matrix(A - 10.0 * sp.diags(A.diagonal()) @ sp.diags(np.tile([0.0, 0.2], n // 2)))
    eigenvalues = np.linalg.eigvalsh(A.toarray())
    b = np.random.default_rng(3).standard_normal(n)
    superlu = linalg.factorize(A, backend="superlu")
    cholmod = linalg.factorize(A, backend="cholmod")
    assert superlu is not None and cholmod is not None
    assert superlu.negative_pivots == cholmod.negative_pivots == np.count_nonzero(eigenvalues < 0)
    assert cholmod.negative_pivots > 0
    x, y = superlu.solve(b), cholmod.solve(b)
    assert np.linalg.norm(x - y) <= 1e-8 * np.linalg.norm(x)


def test_default_backend_is_fastest_available(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(linalg.ENVIRONMENT_VARIABLE, raising=False)
    assert linalg._default_backend() == linalg.available_backends()[0]


def test_environment_overrides_default(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(linalg.ENVIRONMENT_VARIABLE, "SuperLU")
    assert linalg._default_backend() == "superlu"
    monkeypatch.setenv(linalg.ENVIRONMENT_VARIABLE, "umfpack")
    with pytest.raises(ValueError, match="expected one of"):
        linalg._default_backend()


def test_unknown_backend_is_rejected() -> None:
    with pytest.raises(ValueError, match="not available"):
        linalg.factorize(sp.identity(2, format="csc"), backend="umfpack")


@pytest.mark.parametrize("backend", BACKENDS)
def test_without_inertia_an_indefinite_matrix_gives_none(backend: str) -> None:
    A = laplacian_2d(20) - 0.5 * sp.identity(400, format="csc")  # lambda_min ~ 0.045
    assert linalg.factorize(A, backend=backend).negative_pivots > 0
    assert linalg.factorize(A, backend=backend, inertia=False) is None
    assert linalg.factorize(laplacian_2d(20), backend=backend, inertia=False) is not None
