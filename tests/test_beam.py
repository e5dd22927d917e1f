"""3D corotational beams: derivatives at large rotations, invariance, the linear limit, and
solver-level closed forms (elastica, rolled-up circle, Euler load).

Tangent checks perturb rotational DOF k of node i as R_i <- expm(skew(h e_k)) R_i and
translations additively (`State.updated`), exactly the increments the solver applies.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from endopipe.fem.elements.beam import BeamElementSet, tube_section
from endopipe.fem.state import DofMap, State, rotation_matrix, rotation_vector, skew

E_MT, D_OUT, D_IN = 1.2e9, 25e-3, 17e-3


def make_beams(x0, conn, E=2.0, G=0.7, A=1.3, I=0.4, J=0.9, ref=None, name="beams"):
    dm = DofMap(len(x0), np.arange(len(x0)))
    conn = np.asarray(conn)
    bs = BeamElementSet(name, conn, x0, dm.beam_element_dofs(conn), dm.rot_index_of_node[conn], E, G, A, I, J,
                        reference_vectors=ref)
    return bs, dm


def random_state(x0, rng, rigid_angle=2.5, rot_noise=0.3, pos_noise=0.1):
    """A large rigid rotation Q (angle `rigid_angle` > 1 rad) and translation, plus deformation."""
    axis = rng.normal(size=3)
    Q = rotation_matrix(rigid_angle * axis / np.linalg.norm(axis))
    st = State.initial(x0, len(x0))
    st.u_um = (x0 + pos_noise * rng.normal(size=x0.shape)) @ Q.T + rng.normal(size=3) - x0
    st.rot = Q @ rotation_matrix(rot_noise * rng.normal(size=(len(x0), 3)))
    return st, Q


def fd_element_tangent(bs, dm, state, h=1e-6):
    """Central differences of fe (n, 12) w.r.t. each element's 12 DOF increments."""
    n = len(bs.conn)
    out = np.zeros((n, 12, 12))
    for k in range(12):
        for e in range(n):
            du = np.zeros(dm.n_dofs)
            du[bs.dofs[e, k]] = h
            fp, _ = bs.evaluate(state.updated(du), {})
            fm, _ = bs.evaluate(state.updated(-du), {})
            out[e, :, k] = (fp[e] - fm[e]) / (2 * h)
    return out


def chain(n_el, rng, length=1.0):
    """A kinked chain of n_el straight elements of random directions (a 'curved' filament)."""
    steps = rng.normal(size=(n_el, 3))
    steps = length * steps / np.linalg.norm(steps, axis=1, keepdims=True)
    steps[:, 0] += 1.5 * length  # keep the kinks moderate
    x0 = np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    return x0, conn


def linear_eb_stiffness(L, EA, GJ, EI):
    """Textbook 12 x 12 Euler-Bernoulli stiffness, local axes (x along the beam), DOF order
    [u_a, theta_a, u_b, theta_b] (e.g. Przemieniecki, Theory of Matrix Structural Analysis)."""
    k = np.zeros((12, 12))
    ux, tx = [0, 6], [3, 9]
    k[np.ix_(ux, ux)] = EA / L * np.array([[1, -1], [-1, 1]])
    k[np.ix_(tx, tx)] = GJ / L * np.array([[1, -1], [-1, 1]])
    b = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                              [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    vz = [1, 5, 7, 11]  # v, theta_z
    k[np.ix_(vz, vz)] = b
    wy = [2, 4, 8, 10]  # w, theta_y (theta_y = -dw/dx)
    flip = np.diag([1, -1, 1, -1])
    k[np.ix_(wy, wy)] = flip @ b @ flip
    return k


# ---------------------------------------------------------------------------------------------
def test_tube_section_spec_numbers():
    sec = tube_section(D_OUT, D_IN)
    assert sec.area_um2 == pytest.approx(2.639e-4, rel=5e-4)  # pi (D^2 - d^2) / 4
    assert sec.second_moment_um4 == pytest.approx(1.507e-8, rel=5e-4)  # pi (D^4 - d^4) / 64
    assert E_MT * sec.second_moment_um4 == pytest.approx(18.1, rel=3e-3)  # EI, pN um^2
    assert sec.polar_moment_um4 == pytest.approx(2 * sec.second_moment_um4, rel=1e-15)
    assert sec.area_um2 == pytest.approx(np.pi * (D_OUT**2 - D_IN**2) / 4, rel=1e-15)
    with pytest.raises(ValueError, match="inner_diameter_um"):
        tube_section(0.01, 0.02)


def test_angle_from_sine_helper():
    # F(q) = asin(sqrt q) / sqrt q and its derivatives on both branches (series below q = 1e-2),
    # against the series sum_n C(2n, n) / (4^n (2n + 1)) q^n to 60 terms (q <= 0.3) and
    # central differences (q = 0.9)
    from math import comb

    from endopipe.fem.elements.beam import _asin_ratio

    q = np.array([0.0, 1e-6, 9.9e-3, 1.01e-2, 0.3])
    F, F1, F2 = _asin_ratio(q)
    n = np.arange(60)
    c = np.array([comb(2 * k, k) / (4.0**k * (2 * k + 1)) for k in n])
    powers = q[:, None] ** n
    np.testing.assert_allclose(F, powers @ c, rtol=1e-14)
    np.testing.assert_allclose(F1, powers[:, :-1] @ (n * c)[1:], rtol=1e-12)
    np.testing.assert_allclose(F2, powers[:, :-2] @ (n * (n - 1) * c)[2:], rtol=1e-10)
    h = 1e-6
    (Fp, F1p, _), (Fm, F1m, _) = _asin_ratio(np.array([0.9 + h])), _asin_ratio(np.array([0.9 - h]))
    F, F1, F2 = _asin_ratio(np.array([0.9]))
    assert F[0] == pytest.approx(np.arcsin(np.sqrt(0.9)) / np.sqrt(0.9), rel=1e-14)
    assert F1[0] == pytest.approx((Fp[0] - Fm[0]) / (2 * h), rel=1e-8)
    assert F2[0] == pytest.approx((F1p[0] - F1m[0]) / (2 * h), rel=1e-8)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tangent_matches_central_differences_at_large_rotations(seed):
    rng = np.random.default_rng(seed)
    x0, conn = chain(4, rng)
    bs, dm = make_beams(x0, conn)
    st, Q = random_state(x0, rng, rigid_angle=2.0 + 0.5 * seed, rot_noise=0.35, pos_noise=0.15)
    # large nodal rotations (> 1 rad) and real local deformation
    assert np.all(np.linalg.norm(rotation_vector(st.rot), axis=1) > 1.0)
    out = bs.outputs(st)
    assert np.all(np.abs(out["length_um"] / bs.L_um - 1) > 1e-3)
    assert np.all(out["bending_moment_a_pN_um"] > 0.05 * np.abs(bs.EI_pN_um2 / bs.L_um))
    assert bs.admissible(st)
    _, ke = bs.evaluate(st)
    kfd = fd_element_tangent(bs, dm, st)
    scale = np.abs(ke).max()
    assert np.abs(ke - kfd).max() <= 1e-7 * scale


def test_tangent_near_the_undeformed_state_and_near_pi_rotation():
    # tiny local rotations (the series branch of asin(r)/r) under a 3.1 rad rigid rotation
    rng = np.random.default_rng(7)
    x0, conn = chain(3, rng)
    bs, dm = make_beams(x0, conn)
    st, _ = random_state(x0, rng, rigid_angle=3.1, rot_noise=1e-3, pos_noise=1e-3)
    _, ke = bs.evaluate(st)
    kfd = fd_element_tangent(bs, dm, st, h=1e-7)
    assert np.abs(ke - kfd).max() <= 1e-6 * np.abs(ke).max()


def test_mixed_three_and_six_dof_model():
    # 5 nodes of which only 1, 3, 4 rotate: the beam's DOFs and rotation rows come from DofMap
    rng = np.random.default_rng(10)
    x0 = rng.normal(size=(5, 3))
    dm = DofMap(5, np.array([1, 3, 4]))
    conn = np.array([[1, 3], [3, 4]])
    bs = BeamElementSet("mt", conn, x0, dm.beam_element_dofs(conn), dm.rot_index_of_node[conn], 2.0, 0.8, 1.0, 0.3, 0.6)
    assert bs.dofs[0, 3:6].tolist() == [15, 16, 17] and bs.dofs[1, 9:12].tolist() == [21, 22, 23]
    st = State.initial(x0, dm.n_rot)
    Q = rotation_matrix(np.array([1.5, 0.5, -1.0]))
    st.u_um = (x0 + 0.1 * rng.normal(size=x0.shape)) @ Q.T - x0
    st.rot = Q @ rotation_matrix(0.3 * rng.normal(size=(3, 3)))
    assert bs.admissible(st)
    _, ke = bs.evaluate(st)
    kfd = fd_element_tangent(bs, dm, st)
    assert np.abs(ke - kfd).max() <= 1e-7 * np.abs(ke).max()


def test_forces_are_gradient_of_energy():
    rng = np.random.default_rng(4)
    x0, conn = chain(4, rng)
    bs, dm = make_beams(x0, conn)
    st, _ = random_state(x0, rng, rigid_angle=2.0, rot_noise=0.3, pos_noise=0.1)
    fe, _ = bs.evaluate(st)
    f = np.zeros(dm.n_dofs)
    np.add.at(f, bs.dofs, fe)
    h = 1e-6
    g = np.zeros(dm.n_dofs)
    for j in range(dm.n_dofs):
        du = np.zeros(dm.n_dofs)
        du[j] = h
        g[j] = (bs.energy(st.updated(du)) - bs.energy(st.updated(-du))) / (2 * h)
    assert np.abs(f - g).max() <= 1e-8 * np.abs(f).max()


def test_skew_part_of_tangent_is_the_nodal_moment():
    # ke - ke^T = -skew(fe_w,i) on the rotation block of node i, symmetric elsewhere
    rng = np.random.default_rng(5)
    x0, conn = chain(3, rng)
    bs, _ = make_beams(x0, conn)
    st, _ = random_state(x0, rng)
    fe, ke = bs.evaluate(st)
    expect = np.zeros_like(ke)
    expect[:, 3:6, 3:6] = -skew(fe[:, 3:6])
    expect[:, 9:12, 9:12] = -skew(fe[:, 9:12])
    assert np.abs(ke - np.swapaxes(ke, 1, 2) - expect).max() <= 1e-12 * np.abs(ke).max()


def test_rigid_motion_invariance():
    rng = np.random.default_rng(6)
    x0, conn = chain(4, rng)
    bs, dm = make_beams(x0, conn)
    # from the reference state: zero forces and energy after a large rigid motion
    Q = rotation_matrix(np.array([1.9, -2.2, 0.7]))  # 3.0 rad
    c = np.array([3.0, -1.0, 2.0])
    st = State.initial(x0, len(x0))
    st.u_um = x0 @ Q.T + c - x0
    st.rot[:] = Q
    fe, _ = bs.evaluate(st)
    assert np.abs(fe).max() <= 1e-12 * np.abs(bs.EA_pN).max()
    assert bs.energy(st) <= 1e-24 * np.abs(bs.EA_pN).max()
    # from a deformed state: forces rotate with Q, energy and outputs unchanged
    st1, _ = random_state(x0, rng)
    st2 = State(x0, st1.x_um @ Q.T + c - x0, Q @ st1.rot)
    fe1, ke1 = bs.evaluate(st1)
    fe2, ke2 = bs.evaluate(st2)
    T = np.kron(np.eye(4), Q)
    np.testing.assert_allclose(fe2, fe1 @ T.T, atol=1e-11 * np.abs(fe1).max())
    np.testing.assert_allclose(ke2, T @ ke1 @ T.T, atol=1e-11 * np.abs(ke1).max())
    assert bs.energy(st2) == pytest.approx(bs.energy(st1), rel=1e-12)
    o1, o2 = bs.outputs(st1), bs.outputs(st2)
    for key in ("axial_force_pN", "bending_moment_a_pN_um", "bending_moment_b_pN_um", "torque_pN_um"):
        np.testing.assert_allclose(o2[key], o1[key], rtol=1e-10, atol=1e-12)


def test_results_do_not_depend_on_reference_vectors():
    rng = np.random.default_rng(8)
    x0, conn = chain(4, rng)
    bs1, _ = make_beams(x0, conn)
    bs2, _ = make_beams(x0, conn, ref=rng.normal(size=(4, 3)))
    st, _ = random_state(x0, rng)
    fe1, ke1 = bs1.evaluate(st)
    fe2, ke2 = bs2.evaluate(st)
    np.testing.assert_allclose(fe2, fe1, atol=1e-12 * np.abs(fe1).max())
    np.testing.assert_allclose(ke2, ke1, atol=1e-12 * np.abs(ke1).max())
    assert bs2.energy(st) == pytest.approx(bs1.energy(st), rel=1e-12)


def test_small_deformation_limit_is_linear_euler_bernoulli():
    # one element along a skew direction with the microtubule's section
    sec = tube_section(D_OUT, D_IN)
    G = E_MT / (2 * 1.3)
    direction = np.array([1.0, 2.0, -2.0]) / 3.0
    L = 0.7
    x0 = np.array([[0.1, 0.2, 0.3], [0.1, 0.2, 0.3] + L * direction])
    bs, dm = make_beams(x0, [[0, 1]], E=E_MT, G=G, A=sec.area_um2, I=sec.second_moment_um4, J=sec.polar_moment_um4)
    # local frame: x along the element, y, z any orthonormal completion (isotropic section)
    y = np.cross(direction, [0.0, 0.0, 1.0])
    y /= np.linalg.norm(y)
    lam = np.stack([direction, y, np.cross(direction, y)], axis=1)  # columns: local axes
    T = np.kron(np.eye(4), lam)
    k_lin = T @ linear_eb_stiffness(L, E_MT * sec.area_um2, G * sec.polar_moment_um4,
                                    E_MT * sec.second_moment_um4) @ T.T
    st0 = State.initial(x0, 2)
    fe0, ke0 = bs.evaluate(st0)
    assert np.all(fe0 == 0.0)
    assert np.abs(ke0 - k_lin).max() <= 1e-10 * np.abs(k_lin).max()
    # and the response to a small displacement is k_lin d up to O(d^2) (rel 1e-5 at 1e-6 L)
    rng = np.random.default_rng(9)
    d = 1e-6 * rng.normal(size=12)
    du = np.zeros(dm.n_dofs)
    du[bs.dofs[0]] = d
    fe, _ = bs.evaluate(st0.updated(du))
    np.testing.assert_allclose(fe[0], k_lin @ d, atol=1e-5 * np.abs(k_lin @ d).max())


def test_outputs_pure_bending_and_torsion_closed_forms():
    # element along x, end b rotated by a about z: b_a = 0, b_b = a z -> moments
    # g_a = 2EI/L a, g_b = 4EI/L a; then a twist t about x: T = GJ sin(t) / L (sine measure)
    x0 = np.array([[0.0, 0, 0], [2.0, 0, 0]])
    bs, _ = make_beams(x0, [[0, 1]], E=3.0, G=1.0, A=1.0, I=0.5, J=2.0)
    st = State.initial(x0, 2)
    a = 0.3
    st.rot[1] = rotation_matrix(np.array([0, 0, a]))
    out = bs.outputs(st)
    assert out["bending_moment_a_pN_um"][0] == pytest.approx(2 * 1.5 / 2.0 * a, rel=1e-12)
    assert out["bending_moment_b_pN_um"][0] == pytest.approx(4 * 1.5 / 2.0 * a, rel=1e-12)
    assert out["axial_force_pN"][0] == 0.0 and out["length_um"][0] == pytest.approx(2.0)
    t = 0.2
    st.rot[1] = rotation_matrix(np.array([t, 0, 0]))
    out = bs.outputs(st)
    assert out["torque_pN_um"][0] == pytest.approx(2.0 * np.sin(t) / 2.0, rel=1e-12)
    assert out["bending_moment_a_pN_um"][0] == pytest.approx(0.0, abs=1e-14)


def test_admissible_and_bad_input():
    x0 = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    bs, dm = make_beams(x0[:2], [[0, 1]])
    st = State.initial(x0[:2], 2)
    assert bs.admissible(st)
    st.rot[1] = rotation_matrix(np.array([0, 0, 2.0]))  # local rotation beyond 90 degrees
    assert not bs.admissible(st)
    st = State.initial(x0[:2], 2)
    st.u_um[1] = [-1.0, 0, 0]
    assert not bs.admissible(st)
    with pytest.raises(ValueError, match="zero reference length"):
        make_beams(x0, [[1, 2]])
    with pytest.raises(ValueError, match="parallel"):
        make_beams(x0[:2], [[0, 1]], ref=np.array([[2.0, 0, 0]]))
    with pytest.raises(ValueError, match="second_moment_um4"):
        make_beams(x0[:2], [[0, 1]], I=-1.0)
    dm3 = DofMap(3, np.array([0, 1]))
    with pytest.raises(ValueError, match="rot_nodes"):
        conn = np.array([[1, 2]])
        BeamElementSet("b", conn, x0, np.zeros((1, 12), int), dm3.rot_index_of_node[conn], 1, 1, 1, 1, 1)


# ---------------------------------------------------------------------------------------------
# solver-level closed forms
def _options():
    """Default line search (it also accepts steps that lower the slope du . R: on slender beams
    the residual norm of the first iterate rises although Newton converges quadratically).
    etol = 0: these closed forms are checked to 1e-10 L, so every increment must also pass the
    displacement criterion, not the looser energy one meant for floppy buckled networks."""
    from endopipe.fem.steps import SolverOptions

    return SolverOptions(rtol=1e-7, etol=0.0)


def _cantilever(n_el, L, E, G, sec):
    x0 = np.zeros((n_el + 1, 3))
    x0[:, 0] = np.linspace(0.0, L, n_el + 1)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    bs, dm = make_beams(x0, conn, E=E, G=G, A=sec.area_um2, I=sec.second_moment_um4, J=sec.polar_moment_um4)
    return x0, bs, dm


def elastica_tip_load(k):
    """Inextensible cantilever (L = 1) under a fixed downward tip load, k = P L^2 / EI:
    theta'' = -k cos(theta), theta(0) = 0, theta'(1) = 0 (shooting on theta'(0)).
    Returns (horizontal shortening, downward deflection) of the tip over L."""

    def rhs(s, y):
        return [y[1], -k * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])]

    def end(c):
        return solve_ivp(rhs, (0.0, 1.0), [0.0, c, 0.0, 0.0], rtol=1e-12, atol=1e-13).y[:, -1]

    c = brentq(lambda c: end(c)[1], 1e-9, k, xtol=1e-14)
    _, _, x, y = end(c)
    return 1.0 - x, y


def test_elastica_reference_values():
    # Bisshopp & Drucker (1945), PL^2/EI = 1: tip deflection 0.3017 L, shortening 0.0564 L
    dx, dy = elastica_tip_load(1.0)
    assert dy == pytest.approx(0.3017, abs=2e-4)
    assert dx == pytest.approx(0.0564, abs=2e-4)


def test_cantilever_large_tip_load_matches_elastica():
    from endopipe.fem.newton import solve
    from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce

    L, n_el = 10.0, 20
    sec = tube_section(D_OUT, D_IN)
    x0, bs, dm = _cantilever(n_el, L, E_MT, E_MT / 2.6, sec)
    EI = bs.EI_pN_um2[0]
    clamp = np.concatenate([dm.translation_dofs(0), dm.rotation_dofs(0)])
    tip_y = int(dm.translation_dofs(n_el)[1])
    steps, loads = [], (1.0, 2.0, 5.0)
    for k in loads:
        P = k * EI / L**2
        steps.append(LoadStep(f"P={k}", dirichlet=[Dirichlet(clamp, 0.0)],
                                     forces=[NodalForce([tip_y], [-P])], n_increments=4))
    tips = {}

    def record(rec, state, result):
        if rec["load_fraction"] >= 1.0 - 1e-12:
            tips[loads[rec["step_index"]]] = state.u_um[n_el].copy()

    res = solve([bs], dm, State.initial(x0, dm.n_rot), steps, _options(),
                       on_increment=record)
    assert res.complete
    for k in loads:
        dx, dy = elastica_tip_load(k)
        u = tips[k]
        # 20 elements: within 0.2% of the elastica (measured: <= 3e-4 in deflection, 4e-4 in
        # shortening)
        assert -u[1] / L == pytest.approx(dy, rel=2e-3)
        assert -u[0] / L == pytest.approx(dx, rel=2e-3)
        assert abs(u[2]) < 1e-9 * L


def test_tip_moment_rolls_cantilever_into_a_circle():
    """M = 2 pi EI / L: every element subtends 2 pi / n and has its reference length (N = 0),
    so the nodes sit on the regular polygon inscribed in a circle, and the tip comes back to
    the clamp with its rotation the identity (exact up to the solver tolerance)."""
    from endopipe.fem.newton import solve
    from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce

    L, n_el = 10.0, 20
    sec = tube_section(D_OUT, D_IN)
    x0, bs, dm = _cantilever(n_el, L, E_MT, E_MT / 2.6, sec)
    EI = bs.EI_pN_um2[0]
    M = 2 * np.pi * EI / L
    clamp = np.concatenate([dm.translation_dofs(0), dm.rotation_dofs(0)])
    tip_mz = int(dm.rotation_dofs(n_el)[2])
    steps = [LoadStep("roll", dirichlet=[Dirichlet(clamp, 0.0)],
                             forces=[NodalForce([tip_mz], [M])], n_increments=20)]
    res = solve([bs], dm, State.initial(x0, dm.n_rot), steps, _options())
    assert res.complete
    x = res.state.x_um
    alpha = 2 * np.pi / n_el
    radius = (L / n_el) / (2 * np.sin(alpha / 2))
    k = np.arange(n_el + 1)
    expect = np.stack([radius * np.sin(k * alpha), radius * (1 - np.cos(k * alpha)), 0 * k], axis=1)
    assert np.abs(x - expect).max() <= 1e-10 * L  # measured 1e-14
    assert np.linalg.norm(x[n_el]) <= 1e-10 * L
    assert np.abs(res.state.rot[dm.rot_index_of_node[n_el]] - np.eye(3)).max() <= 1e-10
    # every element carries the moment M and no axial force
    out = bs.outputs(res.state, res.load)
    np.testing.assert_allclose(out["bending_moment_a_pN_um"], M, rtol=1e-9)
    np.testing.assert_allclose(out["bending_moment_b_pN_um"], M, rtol=1e-9)
    # round-off floor of N = EA (l - L) / L: EA eps |u| / L ~ 1e-8 pN here
    assert np.abs(out["axial_force_pN"]).max() <= 1e-7 * M / L


def test_imperfect_column_approaches_euler_load():
    """Pinned-pinned column with a sine imperfection a0 sin(pi x / L): linear theory gives the
    midspan deflection a0 / (1 - P / P_E) (Timoshenko & Gere, Theory of Elastic Stability, 1.12);
    a Southwell plot (delta / P against delta, delta the added deflection) has slope 1 / P_E,
    P_E = pi^2 EI / L^2.  With 20 elements the Southwell load is 1.0022 P_E (tolerance 0.5%)."""
    from endopipe.fem.newton import solve
    from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce

    L, n_el, a0 = 10.0, 20, 0.01
    sec = tube_section(D_OUT, D_IN)
    s = np.linspace(0.0, L, n_el + 1)
    x0 = np.stack([s, a0 * np.sin(np.pi * s / L), 0 * s], axis=1)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    bs, dm = make_beams(x0, conn, E=E_MT, G=E_MT / 2.6, A=sec.area_um2, I=sec.second_moment_um4,
                        J=sec.polar_moment_um4)
    EI = bs.EI_pN_um2[0]
    P_E = np.pi**2 * EI / L**2
    pins = np.concatenate([dm.translation_dofs(0), [dm.rotation_dofs(0)[0]], dm.translation_dofs(n_el)[1:]])
    end_x = int(dm.translation_dofs(n_el)[0])
    ratios = (0.3, 0.5, 0.7, 0.8, 0.9)
    steps = [LoadStep(f"P={r}", dirichlet=[Dirichlet(pins, 0.0)],
                             forces=[NodalForce([end_x], [-r * P_E])], n_increments=2) for r in ratios]
    mid = {}

    def record(rec, state, result):
        if rec["load_fraction"] >= 1.0 - 1e-12:
            mid[ratios[rec["step_index"]]] = state.u_um[n_el // 2, 1]

    res = solve([bs], dm, State.initial(x0, dm.n_rot), steps, _options(),
                       on_increment=record)
    assert res.complete
    delta = np.array([mid[r] for r in ratios])
    P = np.array(ratios) * P_E
    # amplification a0 (P / P_E) / (1 - P / P_E), within 3% at 0.9 P_E, where 1 / (1 - P / P_E) = 10
    # amplifies the 0.2% discretisation error of the buckling load
    np.testing.assert_allclose(delta, a0 * np.array(ratios) / (1 - np.array(ratios)), rtol=3e-2)
    slope = np.polyfit(delta, delta / P, 1)[0]
    assert 1.0 / slope == pytest.approx(P_E, rel=5e-3)
