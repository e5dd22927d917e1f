"""Tension-only prestrained trusses: law, derivatives, invariance, SPEC numbers, a cable net.

Closed forms are written out next to each check with their tolerance.
"""
import numpy as np
import pytest

from endopipe.fem.elements.truss import TrussElementSet, axial_stiffness_pN
from endopipe.fem.state import DofMap, State, rotation_matrix


def make_set(x0, conn, EA=2.0e3, eps0=-0.24, tension_only=True, name="trusses"):
    dm = DofMap(len(x0), np.zeros(0, dtype=np.int64))
    conn = np.asarray(conn)
    return TrussElementSet(name, conn, x0, dm.solid_element_dofs(conn), EA, eps0, tension_only), dm


def displaced(x0, u):
    st = State.initial(x0, 0)
    st.u_um = np.asarray(u, float).copy()
    return st


def assembled(es, dm, state, load):
    fe, ke = es.evaluate(state, load)
    f = np.zeros(dm.n_dofs)
    np.add.at(f, es.dofs, fe)
    return f, fe, ke


def fd_tangent(es, state, load, h=1e-6):
    """Central differences of fe per element: column k moves DOF k of that element only."""
    fe0, _ = es.evaluate(state, load)
    n, m = fe0.shape
    out = np.zeros((n, m, m))
    for k in range(m):
        for sign in (1.0, -1.0):
            u = state.u_um.copy().reshape(-1)
            # every element moves its own k-th DOF; elements sharing nodes are tested separately
            np.add.at(u, es.dofs[:, k], sign * h)
            fe, _ = es.evaluate(displaced(state.x0_um, u.reshape(-1, 3)), load)
            out[:, :, k] += sign * fe / (2 * h)
    return out


# ---------------------------------------------------------------------------------------------
def test_spec_axial_stiffnesses():
    # EA = E pi d^2 / 4, SPEC: AF 3.50e4, IF 1.57e5, AB 1.67e4 pN (3 significant digits)
    assert axial_stiffness_pN(2.2e9, 4.5e-3) == pytest.approx(3.50e4, rel=5e-3)
    assert axial_stiffness_pN(2.0e9, 10e-3) == pytest.approx(1.57e5, rel=5e-3)
    assert axial_stiffness_pN(0.34e6, 0.25) == pytest.approx(1.67e4, rel=5e-3)
    # exact values
    assert axial_stiffness_pN(2.2e9, 4.5e-3) == pytest.approx(2.2e9 * np.pi * 4.5e-3**2 / 4, rel=1e-14)


@pytest.mark.parametrize("stretch,expect_slack", [(0.77, False), (0.75, True), (1.3, False)])
def test_tangent_matches_central_differences_either_side_of_slack(stretch, expect_slack):
    # disjoint trusses (no shared node) in random directions; slack point at l = 0.76 L
    rng = np.random.default_rng(1)
    n = 6
    xa = rng.normal(size=(n, 3))
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    L = rng.uniform(0.5, 2.0, n)
    x0 = np.concatenate([xa, xa + L[:, None] * dirs])
    conn = np.stack([np.arange(n), np.arange(n) + n], axis=1)
    es, dm = make_set(x0, conn, EA=rng.uniform(1e3, 5e3, n), eps0=-0.24)
    # new direction (rotated and tilted) with |x_b - x_a| = stretch * L
    new_dirs = rng.normal(size=(n, 3))
    new_dirs /= np.linalg.norm(new_dirs, axis=1, keepdims=True)
    xb_new = xa + 0.1 * rng.normal(size=(n, 3))
    xa_new = xb_new - stretch * L[:, None] * new_dirs
    st = displaced(x0, np.concatenate([xa_new, xb_new]) - x0)
    out = es.outputs(st, {"prestrain_scale": 1.0})
    assert np.all(out["slack"] == expect_slack)
    np.testing.assert_allclose(out["length_um"], stretch * L, rtol=1e-12)
    _, ke = es.evaluate(st, {"prestrain_scale": 1.0})
    kfd = fd_tangent(es, st, {"prestrain_scale": 1.0})
    scale = np.abs(es.EA_pN / es.L_um).max()
    assert np.abs(ke - kfd).max() <= 1e-7 * scale
    if expect_slack:
        assert np.all(ke == 0.0)


def test_forces_are_gradient_of_energy():
    # a small net with shared nodes, some trusses taut and some slack
    rng = np.random.default_rng(2)
    x0 = rng.normal(size=(6, 3)) * 2.0
    conn = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [0, 3], [1, 4]])
    es, dm = make_set(x0, conn, EA=rng.uniform(1e3, 5e3, len(conn)), eps0=rng.uniform(-0.3, 0.3, len(conn)))
    st = displaced(x0, 0.3 * rng.normal(size=x0.shape))
    load = {"prestrain_scale": 0.7}
    slack = es.outputs(st, load)["slack"]
    assert slack.any() and (~slack).any()
    f, _, _ = assembled(es, dm, st, load)
    h = 1e-6
    g = np.zeros_like(f)
    for j in range(f.size):
        u = st.u_um.reshape(-1).copy()
        u[j] += h
        ep = es.energy(displaced(x0, u.reshape(-1, 3)), load)
        u[j] -= 2 * h
        em = es.energy(displaced(x0, u.reshape(-1, 3)), load)
        g[j] = (ep - em) / (2 * h)
    assert np.abs(f - g).max() <= 1e-7 * np.abs(f).max()


def test_prestress_at_zero_displacement():
    # eps0 = -0.24: N = 0.24 EA at zero displacement; internal forces fe_a = -N e, fe_b = +N e
    # (the residual; the truss pulls node a along +e); with prestrain_scale s: N = 0.24 s EA,
    # energy EA L / 2 (0.24 s)^2
    EA = axial_stiffness_pN(2.2e9, 4.5e-3)
    x0 = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]])  # L = 5, e = (0.6, 0.8, 0)
    es, dm = make_set(x0, [[0, 1]], EA=EA, eps0=-0.24)
    st = State.initial(x0, 0)
    for s in (1.0, 0.5):
        fe, ke = es.evaluate(st, {"prestrain_scale": s})
        N = 0.24 * s * EA
        np.testing.assert_allclose(fe[0], N * np.array([-0.6, -0.8, 0.0, 0.6, 0.8, 0.0]), rtol=1e-13)
        assert es.outputs(st, {"prestrain_scale": s})["force_pN"][0] == pytest.approx(N, rel=1e-13)
        assert es.energy(st, {"prestrain_scale": s}) == pytest.approx(EA * 5.0 / 2 * (0.24 * s) ** 2, rel=1e-13)
        # geometric stiffness N / l across the truss, EA / L + 0 along it
        e = np.array([0.6, 0.8, 0.0])
        k = EA / 5.0 * np.outer(e, e) + N / 5.0 * (np.eye(3) - np.outer(e, e))
        np.testing.assert_allclose(ke[0][:3, :3], k, rtol=1e-12)
    assert 0.24 * EA == pytest.approx(8.4e3, rel=5e-3)  # SPEC: 8.4 nN per AF


def test_wavy_filament_slack_until_twenty_percent():
    # eps0 = +0.2: N = 0 for strains below 0.2, then N = EA (eps - 0.2)
    EA = axial_stiffness_pN(2.0e9, 10e-3)
    x0 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    es, _ = make_set(x0, [[0, 1]], EA=EA, eps0=0.2)
    for eps in (-0.3, 0.0, 0.1, 0.199):
        st = displaced(x0, [[0, 0, 0], [0, 0, 2.0 * eps]])
        fe, ke = es.evaluate(st, {})
        out = es.outputs(st, {})
        assert out["slack"][0] and out["force_pN"][0] == 0.0
        assert np.all(fe == 0.0) and np.all(ke == 0.0) and es.energy(st, {}) == 0.0
        assert out["strain_eng"][0] == pytest.approx(eps, rel=1e-12, abs=1e-15)
    st = displaced(x0, [[0, 0, 0], [0, 0, 2.0 * 0.25]])
    fe, _ = es.evaluate(st, {})
    assert fe[0, 5] == pytest.approx(0.05 * EA, rel=1e-12)
    assert not es.outputs(st, {})["slack"][0]


def test_compression_kept_when_not_tension_only():
    x0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    es, _ = make_set(x0, [[0, 1]], EA=100.0, eps0=0.0, tension_only=False)
    st = displaced(x0, [[0, 0, 0], [-0.1, 0, 0]])
    fe, _ = es.evaluate(st, {})
    assert fe[0, 3] == pytest.approx(-10.0, rel=1e-12)  # N = EA eps = -10 pN
    assert es.energy(st, {}) == pytest.approx(0.5 * 100.0 * 0.01, rel=1e-12)


def test_rigid_rotation_invariance():
    rng = np.random.default_rng(3)
    x0 = rng.normal(size=(5, 3))
    conn = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 0], [0, 2]])
    es, dm = make_set(x0, conn, EA=1e3, eps0=rng.uniform(-0.24, 0.2, len(conn)))
    x = x0 + 0.2 * rng.normal(size=x0.shape)
    Q = rotation_matrix(np.array([2.0, -1.0, 0.5]))
    c = np.array([5.0, -3.0, 1.0])
    st1 = displaced(x0, x - x0)
    st2 = displaced(x0, x @ Q.T + c - x0)
    fe1, ke1 = es.evaluate(st1, {})
    fe2, ke2 = es.evaluate(st2, {})
    T = np.kron(np.eye(2), Q)
    np.testing.assert_allclose(fe2, fe1 @ T.T, atol=1e-10 * np.abs(fe1).max())
    np.testing.assert_allclose(ke2, T @ ke1 @ T.T, atol=1e-10 * np.abs(ke1).max())
    assert es.energy(st2, {}) == pytest.approx(es.energy(st1, {}), rel=1e-12)
    # and a rigid motion of the reference leaves a prestrain-free net unloaded
    es0, _ = make_set(x0, conn, EA=1e3, eps0=0.0)
    fe0, _ = es0.evaluate(displaced(x0, x0 @ Q.T + c - x0), {})
    assert np.abs(fe0).max() <= 1e-10


def test_admissible_and_bad_input():
    x0 = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    es, dm = make_set(x0[:2], [[0, 1]])
    assert es.admissible(State.initial(x0[:2], 0))
    assert not es.admissible(displaced(x0[:2], [[0, 0, 0], [-1.0, 0, 0]]))
    with pytest.raises(ValueError, match="zero reference length"):
        make_set(x0, [[1, 2]])
    with pytest.raises(ValueError, match="EA_pN"):
        make_set(x0, [[0, 1]], EA=[1.0, 2.0])
    with pytest.raises(ValueError, match="EA_pN must be positive"):
        make_set(x0, [[0, 1]], EA=-1.0)
    with pytest.raises(ValueError, match="conn"):
        make_set(x0, [[0, 5]])
    with pytest.raises(ValueError, match="dofs"):
        TrussElementSet("t", np.array([[0, 1]]), x0, np.zeros((1, 3), int), 1.0, 0.0)
    with pytest.raises(ValueError, match="diameter_um"):
        axial_stiffness_pN(1e9, -1.0)


# ---------------------------------------------------------------------------------------------
def test_prestressed_star_with_hanging_load_matches_statics():
    """Four prestressed cables (eps0 = -0.24) from (+-a, 0, 0), (0, +-a, 0) to a centre node,
    plus four wavy diagonal cables (eps0 = +0.2) that stay slack; a load P hangs at the centre.

    Statics of the sagged centre at depth w: l = sqrt(a^2 + w^2), N = EA (l / a - 1 + 0.24),
    4 N w / l = P.  We pick w, compute P from it, apply P and compare (rel 1e-6)."""
    from endopipe.fem.newton import solve
    from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce, SolverOptions

    a, EA = 2.0, 3.5e4
    x0 = np.array([[0, 0, 0], [a, 0, 0], [-a, 0, 0], [0, a, 0], [0, -a, 0]], float)
    # the wavy cables join neighbouring supports, which are fixed: strain 0 < 0.2, always slack
    dm = DofMap(len(x0), np.zeros(0, dtype=np.int64))
    conn_af = np.array([[0, 1], [0, 2], [0, 3], [0, 4]])
    conn_if = np.array([[1, 3], [3, 2], [2, 4], [4, 1]])
    af = TrussElementSet("AF", conn_af, x0, dm.solid_element_dofs(conn_af), EA, -0.24)
    if_ = TrussElementSet("IF", conn_if, x0, dm.solid_element_dofs(conn_if), 1.57e5, 0.2)
    w = 0.35
    l = np.hypot(a, w)
    N = EA * (l / a - 1.0 + 0.24)
    P = 4.0 * N * w / l
    supports = dm.translation_dofs(np.arange(1, 5)).ravel()
    centre_z = int(dm.translation_dofs(0)[2])
    steps = [
        LoadStep("prestress", dirichlet=[Dirichlet(supports, 0.0)], parameters={"prestrain_scale": 1.0}, n_increments=2),
        LoadStep("hang", dirichlet=[Dirichlet(supports, 0.0)],
                        forces=[NodalForce([centre_z], [-P])], parameters={"prestrain_scale": 1.0}, n_increments=5),
    ]
    res = solve([af, if_], dm, State.initial(x0, 0), steps, SolverOptions(rtol=1e-10))
    assert res.complete
    # after the prestress step the centre has not moved (symmetry); after the load it sits at -w
    u = res.state.u_um
    assert u[0, 2] == pytest.approx(-w, rel=1e-6)
    assert abs(u[0, 0]) < 1e-9 and abs(u[0, 1]) < 1e-9
    out = af.outputs(res.state, res.load)
    np.testing.assert_allclose(out["force_pN"], N, rtol=1e-6)
    assert np.all(if_.outputs(res.state, res.load)["slack"])
    # vertical reactions carry the load: sum = P (rel 1e-6)
    rz = res.reaction(dm.translation_dofs(np.arange(1, 5))[:, 2])
    assert rz.sum() == pytest.approx(P, rel=1e-6)


@pytest.mark.parametrize("elastic", [-1e-3, 2e-4, 7e-4, 3e-3])
def test_smoothed_slack_law_tangent_energy_and_error_bound(elastic):
    """The C1-rounded slack point: tangent vs central differences, force vs the energy's
    derivative, and |N - N_exact| <= EA delta / 2 (delta = 1e-3 here, wider than the default)."""
    ea, eps0, delta, length = 3.5e4, -0.24, 1e-3, 2.0
    x0 = np.array([[0.0, 0.0, 0.0], [length, 0.0, 0.0]])
    dm = DofMap(2, np.zeros(0, dtype=np.int64))
    conn = np.array([[0, 1]])
    es = TrussElementSet("AF", conn, x0, dm.solid_element_dofs(conn), ea, eps0, slack_smoothing_strain=delta)
    exact = TrussElementSet("AF", conn, x0, dm.solid_element_dofs(conn), ea, eps0)
    stretch = length * (eps0 + elastic)  # elastic strain x = eps - eps0
    u = np.array([[0.0, 0.0, 0.0], [stretch, 0.05, -0.02]])
    u[1, 0] = (np.sqrt((length + stretch) ** 2 - 0.05**2 - 0.02**2)) - length  # |chord| = L (1 + eps)
    st = displaced(x0, u)
    fe, ke = es.evaluate(st, {})
    assert np.allclose(ke[0], fd_tangent(es, st, {}, h=1e-8)[0], atol=1e-6 * ea / length)
    h = 1e-7
    for k in range(3):
        up, um = u.copy(), u.copy()
        up[1, k] += h
        um[1, k] -= h
        dW = (es.energy(displaced(x0, up), {}) - es.energy(displaced(x0, um), {})) / (2 * h)
        assert dW == pytest.approx(fe[0, 3 + k], abs=1e-6 * ea)
    n_smooth = np.linalg.norm(fe[0, 3:])
    n_exact = np.linalg.norm(exact.evaluate(st, {})[0][0, 3:])
    assert abs(n_smooth - n_exact) <= 0.5 * ea * delta + 1e-9
    if elastic >= delta:  # beyond the band the force is the exact one shifted by EA delta / 2
        assert n_smooth == pytest.approx(n_exact - 0.5 * ea * delta, rel=1e-9)
