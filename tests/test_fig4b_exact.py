"""Fig. 4b's material circles in exact kinematics (``annulus.figures.fig4b``).

The circle measures read an exact state's Argyris field along a circle of the reference
sheet.  They are checked on states known in closed form, interpolated exactly by Argyris
(every component a polynomial of degree at most 2), on tiny meshes that are only built,
never run: the rebuilt element quintics against the state's DOFs and across element edges,
the length strain, Green hoop strain and bond-length strains of a stretched saddle against
their closed forms, a rigid motion, and the stress-free imperfect sheet.
"""

import numpy as np
import pytest
from scipy.special import ellipe

from annulus.figures import fig4b
from annulus.scenes import discretize, load_scene

EPS = np.finfo(float).eps
#: A flat full annulus, 3 x 24 elements: the closed-form states need no cyclic symmetry.
FLAT = {"kinematics": "exact", "w": 0.5, "t": 5e-3, "imperfection": "none", "n_r": 3,
        "n_theta": 24}
#: A one-wavelength sector of a mode-6 sheet of amplitude 2 t, 3 x 6 elements.
SECTOR = {"kinematics": "exact", "w": 0.5, "t": 5e-3, "imperfection": "mode 6",
          "amplitude": 2.0, "sector": 1, "elements_per_wavelength": 6}


@pytest.fixture(scope="module")
def flat():
    return discretize(load_scene(None, FLAT))


@pytest.fixture(scope="module")
def sector():
    return discretize(load_scene(None, SECTOR))


def _state(setup, a: float, b: float, rotation: np.ndarray | None = None) -> np.ndarray:
    """``φ = (1 + a) Q X + b x y e_z`` (``Q`` a rotation about an in-plane axis, or I)."""
    q = np.eye(3) if rotation is None else rotation

    def field(p):
        n = p.shape[1]
        value = (1 + a) * q[:, :2] @ p + np.outer(q[:, 2], b * p[0] * p[1])
        value[:2] -= p
        grad = np.repeat(((1 + a) * q[:, :2])[:, :, None], n, axis=2)
        grad[0, 0] -= 1.0
        grad[1, 1] -= 1.0
        grad += q[:, 2][:, None, None] * b * np.array([p[1], p[0]])[None]
        hess = np.zeros((3, 2, 2, n))
        hess[:, 0, 1] = hess[:, 1, 0] = q[:, 2][:, None] * b
        return value, grad, hess

    return setup.space.interpolate(field)


def _conditioning(setup) -> float:
    """The largest condition number of the elements' local 21 x 21 systems."""
    cells = np.arange(setup.mesh.t.shape[1])
    return float(np.linalg.cond(fig4b._local_systems(setup, cells)[2]).max())


def test_rebuilt_quintics_hold_the_dofs_and_are_c1(sector):
    """The rebuilt element quintics take the state's vertex DOFs and join C¹ across edges."""
    setup = sector
    rng = np.random.default_rng(1)
    x = rng.standard_normal(setup.space.size) * 0.1
    # A solve of condition kappa and its sum of 21 terms: a few kappa eps of the DOFs' size.
    dofs = np.abs(setup.space.split(x) * setup.space.scale)
    bound = 21 * _conditioning(setup) * EPS * dofs.max()
    values = setup.space.split(x)[:, setup.space.basis.nodal_dofs[0]]
    mesh = setup.mesh
    for cell_row in range(3):  # each vertex as seen from every element holding it
        cells = np.arange(mesh.t.shape[1])
        centre, s, coefficients = fig4b._element_quintics(setup, x, cells)
        xi = (mesh.p[:, mesh.t[cell_row]] - centre) / s
        at = np.einsum("cnk,kn->cn", coefficients, fig4b._monomials(xi, 0, 0))
        assert np.abs(at - values[:, mesh.t[cell_row]]).max() < bound
    inner = np.flatnonzero(mesh.f2t[1] >= 0)
    mid = 0.5 * (mesh.p[:, mesh.facets[0, inner]] + mesh.p[:, mesh.facets[1, inner]])
    sides = []
    for side in (0, 1):
        centre, s, coefficients = fig4b._element_quintics(setup, x, mesh.f2t[side, inner])
        xi = (mid - centre) / s
        sides.append([np.einsum("cnk,kn->cn", coefficients, fig4b._monomials(xi, *d))
                      / s ** sum(d) for d in ((0, 0), (1, 0), (0, 1))])
    h = float(np.min(s))
    for k, (one, other) in enumerate(zip(*sides, strict=True)):
        assert np.abs(one - other).max() < bound / (h if k else 1.0)


def test_stretched_saddle_in_closed_form(flat):
    """Length, Green and bond strains of φ = ((1+a)x, (1+a)y, bxy) on a circle: closed forms."""
    a, b = 0.01, 0.3
    x = _state(flat, a, b)
    for radius in (flat.radii[2], 1.3):  # a node ring, and a circle across the elements
        got = fig4b.material_circle(flat, x, radius, spacings=(0.05, 0.2))
        # |∂φ/∂θ|² = r²(A² + B² cos² 2θ), A = 1 + a, B = b r; L/L0 = (2/π)√(A²+B²) E(m).
        A, B = 1 + a, b * radius
        length = 2 / np.pi * np.sqrt(A**2 + B**2) * ellipe(B**2 / (A**2 + B**2)) - 1
        green = 0.5 * (A**2 - 1 + B**2 / 2)
        # A sum over some 10^3 quadrature points: a few n eps of the integrand (1).
        tol = 10 * 8 * 4 * flat.columns * EPS
        assert got["length"] == pytest.approx(length, abs=tol)
        assert got["green"] == pytest.approx(green, abs=tol)
        for h, bond in got["bond"].items():
            n = round(radius * 2 * np.pi / h)
            theta = (np.arange(n + 1) + 0.5) * 2 * np.pi / n
            curve = np.array([A * radius * np.cos(theta), A * radius * np.sin(theta),
                              b * radius**2 * np.cos(theta) * np.sin(theta)])
            chords = np.linalg.norm(np.diff(curve, axis=1), axis=0)
            assert bond == pytest.approx(chords.mean() / (2 * radius * np.sin(np.pi / n)) - 1,
                                         abs=10 * n * EPS)
        # The chord part, bond less length, is -(<κ²> - 1/r²) h²/24 at leading order: it
        # scales as h², up to the next term's relative (κh)² <= 0.04 (κ <= 1 here, h = 0.2).
        chord = got["chord"]
        assert chord[0.2] < 0 and chord[0.05] / chord[0.2] == pytest.approx(1 / 16, rel=0.05)


def test_a_rigid_motion_has_no_strain(flat):
    """A rigid rotation (about an in-plane axis) strains no circle and no bond."""
    c, s = np.cos(0.7), np.sin(0.7)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    got = fig4b.material_circle(flat, _state(flat, 0.0, 0.0, rotation), 1.2,
                                spacings=(0.01, 0.1))
    n_terms = 8 * 4 * flat.columns
    assert abs(got["length"]) < 10 * n_terms * EPS and abs(got["green"]) < 10 * n_terms * EPS
    for h, bond in got["bond"].items():
        assert abs(bond) < 10 * round(1.2 * 2 * np.pi / h) * EPS


def test_the_stress_free_sheet_is_the_reference(sector):
    """The imperfect sheet at rest: its circles are unstrained, not longer than the flat one."""
    setup = sector
    x = setup.reference_state()  # Argyris interpolant of u = w0 e_z
    radius = float(setup.radii[2])
    got = fig4b.material_circle(setup, x, radius, spacings=(0.05,))
    # The stress-free circle's own excess over the flat one, ½<(∂s w0)²>, is what a flat
    # reference would read as strain; the Argyris interpolant of w0 (a smooth field on a
    # coarse mesh, gradient error O(h⁵)) leaves a measured 3e-5 of it, the bound 1e-3.
    theta = np.linspace(0, setup.angle, 400, endpoint=False)
    _, tangent = fig4b.reference_circle(setup, radius, theta)
    excess = np.mean(0.5 * tangent[2] ** 2) / radius**2
    assert excess > 1e-5
    assert abs(got["length"]) < 1e-3 * excess and abs(got["green"]) < 1e-3 * excess
    assert abs(got["bond"][0.05]) < 1e-3 * excess
    with pytest.raises(ValueError, match="leaves the mesh"):
        fig4b.material_circle(setup, x, 1 + setup.scene.w)


def test_crossings_split_the_circle_into_single_elements(sector):
    """Between two crossings the circle stays in one element: 8 and 16 Gauss points agree."""
    setup = sector
    rng = np.random.default_rng(2)
    x = setup.reference_state() + 1e-3 * rng.standard_normal(setup.space.size)
    radius = 0.5 * (setup.radii[1] + setup.radii[2])  # crosses the quads' diagonals
    breaks = fig4b._crossings(setup, radius)
    assert breaks.size > setup.columns + 1  # more than the columns' edges
    centre = 0.5 * (breaks[:-1] + breaks[1:])
    X = radius * np.array([np.cos(centre), np.sin(centre)])
    spans = setup.mesh.element_finder(mapping=setup.space.basis.mapping)(*X)
    for k in (0.05, 0.95):  # every span lies in the element of its midpoint
        theta = breaks[:-1] + k * np.diff(breaks)
        cells = setup.mesh.element_finder(mapping=setup.space.basis.mapping)(
            *(radius * np.array([np.cos(theta), np.sin(theta)])))
        assert np.array_equal(cells, spans)
    eight = fig4b.material_circle(setup, x, radius, spacings=())
    sixteen = fig4b.material_circle(setup, x, radius, spacings=(), gauss=16)
    n_terms = 16 * breaks.size
    assert eight["green"] == pytest.approx(sixteen["green"], abs=10 * n_terms * EPS)
    assert eight["length"] == pytest.approx(sixteen["length"], abs=10 * n_terms * EPS)


def test_depth_profile_of_a_radial_dilation(flat):
    """φ = (1 + b(r² - r₀²)) X strains the circle r by b(r² - r₀²): zero at r₀, peak deepest."""
    b, r0 = 0.01, 1.47

    def field(p):
        r2 = p[0] ** 2 + p[1] ** 2
        g = b * (r2 - r0**2)
        value = np.vstack([g * p, np.zeros(p.shape[1])])
        grad = np.zeros((3, 2, p.shape[1]))
        hess = np.zeros((3, 2, 2, p.shape[1]))
        for i in range(2):
            for j in range(2):
                grad[i, j] = (i == j) * g + 2 * b * p[i] * p[j]
                for k in range(2):
                    hess[i, j, k] = 2 * b * ((i == j) * p[k] + (i == k) * p[j] + (j == k) * p[i])
        return value, grad, hess

    profile = fig4b.depth_profile(flat, flat.space.interpolate(field), step=2e-3,
                                  deepest=0.05)
    radius = 1.5 - np.array(profile["depth"])
    # A cubic field, interpolated exactly: each circle's strain to rounding (n eps, n terms).
    assert np.allclose(profile["length"], b * (radius**2 - r0**2), rtol=0, atol=1e-12)
    # Linear interpolation across one 2e-3 step of a quadratic: off by (step²/8) g''/g' ~ 4e-7.
    assert profile["zero_depth"] == pytest.approx(1.5 - r0, abs=2e-6)
    assert profile["peak_depth"] == pytest.approx(0.05) and profile["peak"] < 0 < profile["rim"]
