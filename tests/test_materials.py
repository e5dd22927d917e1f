"""Neo-Hookean material (paper eq. (1)) and strain measures against closed forms and finite differences."""
import numpy as np
import pytest
from scipy.optimize import brentq

from endopipe.fem.materials import NeoHookean
from endopipe.fem.strain import engineering_shear_strain, principal_log_strains

G_PA, K_PA = 170.0, 2770.0  # cytoplasm, SPEC Table 1


def random_F(rng, n, amp=0.3):
    F = np.eye(3) + amp * rng.standard_normal((n, 3, 3))
    F[np.linalg.det(F) < 0, :, 0] *= -1.0  # keep J > 0
    return F


def rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


@pytest.fixture
def mat():
    return NeoHookean(G_PA, K_PA)


def central_difference(fn, F, h=1e-6):
    """d fn / dF_kL by central differences, batched over F (n, 3, 3): result (..., 3, 3) appended."""
    out = None
    for k in range(3):
        for L in range(3):
            d = np.zeros((3, 3))
            d[k, L] = h
            col = (fn(F + d) - fn(F - d)) / (2 * h)
            if out is None:
                out = np.zeros(col.shape + (3, 3))
            out[..., k, L] = col
    return out


def test_stress_is_energy_gradient(mat):
    rng = np.random.default_rng(1)
    F = random_F(rng, 6)
    P = mat.first_piola(F)
    P_fd = central_difference(mat.energy_density, F)
    np.testing.assert_allclose(P, P_fd, rtol=0, atol=1e-7 * np.abs(P).max())


def test_tangent_is_stress_gradient_and_symmetric(mat):
    rng = np.random.default_rng(2)
    F = random_F(rng, 6)
    A = mat.tangent(F)
    A_fd = central_difference(mat.first_piola, F)
    np.testing.assert_allclose(A, A_fd, rtol=0, atol=1e-7 * np.abs(A).max())
    np.testing.assert_allclose(A, A.transpose(0, 3, 4, 1, 2), rtol=0, atol=1e-12 * np.abs(A).max())


def test_factored_tangent_matches_full(mat):
    rng = np.random.default_rng(3)
    F = random_F(rng, 5)
    t = mat.tangent_terms(F)
    F_, H = F, t["H"]
    e = np.eye(3)
    c = lambda x: x[:, None, None, None, None]  # noqa: E731
    A = (
        c(t["g"]) * np.einsum("ik,JL->iJkL", e, e)[None]
        + c(t["c_fh"]) * (np.einsum("niJ,nkL->niJkL", F_, H) + np.einsum("niJ,nkL->niJkL", H, F_))
        + c(t["c_hh"]) * np.einsum("niJ,nkL->niJkL", H, H)
        + c(t["c_x"]) * np.einsum("niL,nkJ->niJkL", H, H)
    )
    np.testing.assert_allclose(A, mat.tangent(F), rtol=1e-13, atol=1e-10)
    np.testing.assert_allclose(t["P"], mat.first_piola(F), rtol=1e-13, atol=1e-10)


def test_small_strain_limit_is_isotropic_elasticity(mat):
    mu, lam = G_PA, K_PA - 2.0 * G_PA / 3.0
    e = np.eye(3)
    C_lin = lam * np.einsum("ij,kl->ijkl", e, e) + mu * (np.einsum("ik,jl->ijkl", e, e) + np.einsum("il,jk->ijkl", e, e))
    A0 = mat.tangent(np.eye(3))
    # on symmetric strains the tangent at F = I acts as the linear elasticity tensor
    rng = np.random.default_rng(4)
    eps = rng.standard_normal((3, 3))
    eps = 0.5 * (eps + eps.T)
    np.testing.assert_allclose(np.einsum("ijkl,kl->ij", A0, eps), np.einsum("ijkl,kl->ij", C_lin, eps), rtol=1e-12)
    # and the stress for a tiny strain is sigma = lambda tr(eps) I + 2 mu eps
    s = 1e-7
    P = mat.first_piola(e + s * eps)
    np.testing.assert_allclose(P / s, lam * np.trace(eps) * e + 2 * mu * eps, rtol=1e-5, atol=1e-5 * mu)
    # SPEC Table 1: E = 500 Pa, nu ~ 0.47 (E = 9 K G / (3 K + G) = 499.8 Pa, nu = 7970 / 16960)
    assert mat.youngs_modulus_Pa == pytest.approx(500.0, rel=1e-3)
    assert mat.poisson_ratio == pytest.approx(7970.0 / 16960.0, rel=1e-12)


def test_objectivity(mat):
    rng = np.random.default_rng(5)
    F = random_F(rng, 4)
    Q = rotation(rng)
    np.testing.assert_allclose(mat.energy_density(Q @ F), mat.energy_density(F), rtol=1e-12)
    np.testing.assert_allclose(mat.first_piola(Q @ F), Q @ mat.first_piola(F), rtol=1e-10, atol=1e-10)
    assert np.allclose(mat.energy_density(np.eye(3)), 0) and np.allclose(mat.first_piola(Q), 0, atol=1e-10)


@pytest.mark.parametrize("stretch", [0.6, 1.2, 1.5, 2.0])
def test_uniaxial_stress_closed_form(mat, stretch):
    """F = diag(l, m, m) with zero lateral stress: solve for m, compare P11 with the closed form.

    J = l m^2, I1 = l^2 + 2 m^2, a = G J^(-2/3).  From P = a F + (K J (J - 1) - a I1/3) F^-T:
    P22 = a m + (K J (J - 1) - a I1 / 3) / m = 0,   P11 = a l + (K J (J - 1) - a I1 / 3) / l.
    """
    G, K, l = G_PA, K_PA, stretch

    def parts(m):
        J = l * m * m
        a = G * J ** (-2.0 / 3.0)
        return a, K * J * (J - 1.0) - a * (l * l + 2 * m * m) / 3.0

    def p22(m):
        a, b = parts(m)
        return a * m + b / m

    m = brentq(p22, 0.2, 2.0, xtol=1e-15)
    a, b = parts(m)
    p11 = a * l + b / l
    P = mat.first_piola(np.diag([l, m, m]))
    assert abs(P[1, 1]) < 1e-9 * G and abs(P[2, 2]) < 1e-9 * G
    assert P[0, 0] == pytest.approx(p11, rel=1e-12)
    # incompressible limit check: for K >> G, P11 -> G (l - l^-2)
    inc = NeoHookean(G, 1e6 * G)
    mi = brentq(lambda m: inc.first_piola(np.diag([l, m, m]))[1, 1], 0.2, 2.0, xtol=1e-15)
    assert inc.first_piola(np.diag([l, mi, mi]))[0, 0] == pytest.approx(G * (l - l**-2), rel=1e-4)


def test_bad_parameters_raise():
    with pytest.raises(ValueError, match="shear_modulus_Pa"):
        NeoHookean(-1.0, 10.0)
    with pytest.raises(ValueError, match="bulk_modulus_Pa"):
        NeoHookean(1.0, 0.0)
    with pytest.raises(ValueError, match="3x3"):
        NeoHookean(1.0, 1.0).first_piola(np.eye(2))
    assert np.isnan(NeoHookean(1.0, 1.0).energy_density(np.diag([-1.0, 1.0, 1.0])))


# ---- strain measures -------------------------------------------------------------------


def test_principal_log_strains_of_stretch_and_rotation():
    rng = np.random.default_rng(6)
    l = np.array([1.3, 0.7, 1.05])
    Q = rotation(rng)
    R = rotation(rng)
    F = Q @ np.diag(l) @ R.T  # V = Q diag(l) Q^T
    np.testing.assert_allclose(principal_log_strains(F), np.sort(np.log(l)), rtol=1e-12)
    np.testing.assert_allclose(principal_log_strains(np.stack([np.eye(3), 2 * np.eye(3)])), [[0, 0, 0], [np.log(2)] * 3], atol=1e-14)


@pytest.mark.parametrize("g", [0.1, 0.5, 1.0, 3.0])
def test_simple_shear_angle(g):
    F = np.eye(3)
    F[0, 2] = g  # x += g z
    assert engineering_shear_strain(F, 0, 2) == pytest.approx(np.arctan(g), rel=1e-12)
    assert engineering_shear_strain(F, "z", "x") == pytest.approx(np.arctan(g), rel=1e-12)
    assert engineering_shear_strain(F, "x", "y") == pytest.approx(0.0, abs=1e-15)
    # principal log strains of simple shear: +-asinh(g/2)
    np.testing.assert_allclose(principal_log_strains(F), [-np.arcsinh(g / 2), 0, np.arcsinh(g / 2)], atol=1e-12)


def test_shear_strain_small_strain_and_invariance():
    rng = np.random.default_rng(7)
    eps = 1e-6 * rng.standard_normal((3, 3))
    eps = 0.5 * (eps + eps.T)
    F = np.eye(3) + eps
    assert engineering_shear_strain(F, 0, 1) == pytest.approx(2 * eps[0, 1], rel=1e-5)
    Q = rotation(rng)
    F2 = np.eye(3) + 0.3 * rng.standard_normal((3, 3))
    assert engineering_shear_strain(Q @ F2, 1, 2) == pytest.approx(engineering_shear_strain(F2, 1, 2), rel=1e-12)
    # stretch alone: no angle change
    assert engineering_shear_strain(np.diag([1.5, 0.8, 1.0]), 0, 1) == 0.0
    with pytest.raises(ValueError, match="two different"):
        engineering_shear_strain(F, 1, 1)
    with pytest.raises(ValueError, match="'x', 'y', 'z'"):
        engineering_shear_strain(F, 0, "w")
