"""Neo-Hookean tetrahedra: shape functions, quadrature, derivatives, patch test, closed forms."""
from itertools import permutations
from math import factorial

import numpy as np
import pytest

from endopipe.fem.elements.quadrature import reference_nodes, shape_functions, tet_rule, tri_rule
from endopipe.fem.elements.solid import SolidElementSet
from endopipe.fem.materials import NeoHookean
from endopipe.fem.state import DofMap, State

G_PA, K_PA = 170.0, 2770.0
TET_EDGES = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]


# ---- small meshes ------------------------------------------------------------------------


def box_tet4(n, lengths=(1.0, 1.0, 1.0)):
    """Box [0, Lx] x [0, Ly] x [0, Lz] of n (int or (nx, ny, nz)) cells, each split into 6 tets (Kuhn)."""
    ns = (n, n, n) if np.isscalar(n) else tuple(n)
    axes = [np.linspace(0.0, L, k + 1) for L, k in zip(lengths, ns)]
    x = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    idx = np.arange(x.shape[0]).reshape(*(k + 1 for k in ns))
    base = np.stack([a.ravel() for a in np.meshgrid(*[np.arange(k) for k in ns], indexing="ij")], -1)
    tets = []
    for perm in permutations(range(3)):
        p = base.copy()
        verts = [idx[p[:, 0], p[:, 1], p[:, 2]]]
        for ax in perm:
            p = p.copy()
            p[:, ax] += 1
            verts.append(idx[p[:, 0], p[:, 1], p[:, 2]])
        tets.append(np.stack(verts, -1))
    conn = np.concatenate(tets)
    X = x[conn]
    neg = np.linalg.det(X[:, 1:] - X[:, :1]) < 0
    conn[neg] = conn[neg][:, [0, 2, 1, 3]]
    return x, conn


def to_tet10(x, conn):
    """Add mid-edge nodes (VTK order); returns x, conn10 and {sorted edge: mid node}."""
    e = np.sort(conn[:, TET_EDGES].reshape(-1, 2), axis=1)
    uniq, inv = np.unique(e, axis=0, return_inverse=True)
    mid = 0.5 * (x[uniq[:, 0]] + x[uniq[:, 1]])
    conn10 = np.concatenate([conn, len(x) + inv.reshape(-1, 6)], axis=1)
    edge_mid = {tuple(u): len(x) + k for k, u in enumerate(uniq)}
    return np.concatenate([x, mid]), conn10, edge_mid


def make_set(x, conn, G=G_PA, K=K_PA, **kw):
    dm = DofMap(len(x), [])
    return SolidElementSet("cyto", conn, x, dm.solid_element_dofs(conn), G, K, **kw), dm


def assemble(es, state, n_dofs):
    fe, ke = es.evaluate(state, {})
    f = np.zeros(n_dofs)
    np.add.at(f, es.dofs, fe)
    K = np.zeros((n_dofs, n_dofs))
    np.add.at(K, (es.dofs[:, :, None], es.dofs[:, None, :]), ke)
    return f, K


def global_f(es, state, n_dofs):
    f = np.zeros(n_dofs)
    np.add.at(f, es.dofs, es.evaluate(state, {})[0])
    return f


def rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# ---- shape functions and quadrature -------------------------------------------------------


@pytest.mark.parametrize("kind", ["tet4", "tet10", "tri3", "tri6"])
def test_shape_functions(kind):
    nodes = reference_nodes(kind)
    N, dN = shape_functions(kind, nodes)
    np.testing.assert_allclose(N, np.eye(len(nodes)), atol=1e-14)  # Kronecker property
    rng = np.random.default_rng(0)
    pts = rng.random((20, nodes.shape[1])) / nodes.shape[1]
    N, dN = shape_functions(kind, pts)
    np.testing.assert_allclose(N.sum(axis=1), 1.0, atol=1e-14)  # partition of unity
    np.testing.assert_allclose(dN.sum(axis=1), 0.0, atol=1e-13)
    # reproduces linear fields: sum_a X_a N_a = X and sum_a X_a dN_a = I
    np.testing.assert_allclose(N @ nodes, pts, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ai,qaj->qij", nodes, dN), np.broadcast_to(np.eye(nodes.shape[1]), (20,) + (nodes.shape[1],) * 2), atol=1e-13)
    h = 1e-6
    for j in range(nodes.shape[1]):
        d = np.zeros(nodes.shape[1])
        d[j] = h
        fd = (shape_functions(kind, pts + d)[0] - shape_functions(kind, pts - d)[0]) / (2 * h)
        np.testing.assert_allclose(dN[:, :, j], fd, atol=1e-8)


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5, 6])
def test_quadrature_exactness(degree):
    """int_T xi^a eta^b zeta^c = a! b! c! / (a+b+c+3)!  and  int_T xi^a eta^b = a! b! / (a+b+2)!."""
    p, w = tet_rule(degree)
    assert np.all(w > 0) and np.all(p >= 0) and np.all(p.sum(axis=1) <= 1)
    for a in range(degree + 1):
        for b in range(degree + 1 - a):
            for c in range(degree + 1 - a - b):
                exact = factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3)
                assert np.sum(w * p[:, 0] ** a * p[:, 1] ** b * p[:, 2] ** c) == pytest.approx(exact, rel=1e-12)
    p, w = tri_rule(degree)
    assert np.all(w > 0)
    for a in range(degree + 1):
        for b in range(degree + 1 - a):
            exact = factorial(a) * factorial(b) / factorial(a + b + 2)
            assert np.sum(w * p[:, 0] ** a * p[:, 1] ** b) == pytest.approx(exact, rel=1e-12)
    assert len(tet_rule(2)[1]) == 4 and len(tet_rule(1)[1]) == 1
    with pytest.raises(ValueError, match="quadrature_degree"):
        tet_rule(0)


def _curved_tet10(phi):
    ref = reference_nodes("tet10")
    return phi(ref), np.arange(10)[None]


@pytest.mark.parametrize("a,b,c", [(0.3, -0.2, 0.0), (0.25, 0.1, -0.15)])
def test_curved_tet10_volume(a, b, c):
    """x = (xi + a xi^2, eta + b eta^2 (or b xi eta), zeta + c zeta^2) is reproduced exactly by tet10.

    c = 0, eta + b xi eta: det = (1 + 2 a xi)(1 + b xi), V = 1/6 + (2a + b)/24 + a b / 30 (degree 2 exact).
    c != 0, eta + b eta^2: det = prod(1 + 2 a_i xi_i), V = 1/6 + (a+b+c)/12 + (ab+bc+ca)/30 + abc/90 (degree 3).
    """
    s, Q = 1.7, rotation(np.random.default_rng(3))
    if c == 0.0:
        phi = lambda r: np.stack([r[:, 0] + a * r[:, 0] ** 2, r[:, 1] + b * r[:, 0] * r[:, 1], r[:, 2]], -1)  # noqa: E731
        exact, degree = 1 / 6 + (2 * a + b) / 24 + a * b / 30, 2
    else:
        phi = lambda r: r + np.array([a, b, c]) * r**2  # noqa: E731
        exact, degree = 1 / 6 + (a + b + c) / 12 + (a * b + b * c + c * a) / 30 + a * b * c / 90, 3
    x, conn = _curved_tet10(phi)
    x = s * x @ Q.T + 5.0
    es, _ = make_set(x, conn, quadrature_degree=degree)
    assert es.reference_volume_um3[0] == pytest.approx(s**3 * exact, rel=1e-12)
    assert es.outputs(State.initial(x, 0))["reference_volume_um3"][0] == pytest.approx(s**3 * exact, rel=1e-12)


# ---- derivatives ---------------------------------------------------------------------------


def _random_state(x, rng, amp):
    st = State.initial(x, 0)
    st.u_um[:] = amp * rng.standard_normal(x.shape)
    return st


@pytest.mark.parametrize("kind,degree", [("tet10", None), ("tet10", 3), ("tet4", None), ("tet4", 2)])
def test_tangent_and_residual_vs_finite_differences(kind, degree):
    rng = np.random.default_rng(11)
    x, conn = box_tet4(1)
    if kind == "tet10":
        x, conn, _ = to_tet10(x, conn)
        x = x + 0.02 * rng.standard_normal(x.shape)  # curved reference elements
    es, dm = make_set(x, conn, quadrature_degree=degree)
    st = _random_state(x, rng, 0.08 if kind == "tet4" else 0.03)
    assert es.admissible(st)
    J = np.linalg.det(es.deformation_gradient(st))
    assert J.min() > 0.3 and np.ptp(J) > 0.15  # genuinely non-homogeneous, not inverted
    n = dm.n_dofs
    f, K = assemble(es, st, n)
    h = 1e-6
    K_fd = np.zeros((n, n))
    f_fd = np.zeros(n)
    for d in range(n):
        du = np.zeros(n)
        du[d] = h
        K_fd[:, d] = (global_f(es, st.updated(du), n) - global_f(es, st.updated(-du), n)) / (2 * h)
        f_fd[d] = (es.energy(st.updated(du)) - es.energy(st.updated(-du))) / (2 * h)
    scale = np.abs(K).max()
    assert np.abs(K - K_fd).max() < 1e-6 * scale, np.abs(K - K_fd).max() / scale
    assert np.abs(K - K.T).max() < 1e-10 * scale
    assert np.abs(f - f_fd).max() < 1e-6 * np.abs(f).max()
    np.testing.assert_allclose(es.internal_forces(st), es.evaluate(st)[0], rtol=1e-12, atol=1e-12 * np.abs(f).max())


@pytest.mark.parametrize("kind", ["tet4", "tet10"])
def test_rigid_motion_and_rotated_stress(kind):
    rng = np.random.default_rng(5)
    x, conn = box_tet4(2)
    if kind == "tet10":
        x, conn, _ = to_tet10(x, conn)
    es, dm = make_set(x, conn)
    Q = rotation(rng)
    st = State.initial(x, 0)
    st.u_um[:] = x @ Q.T + np.array([0.3, -1.0, 2.0]) - x
    fe, _ = es.evaluate(st)
    assert np.abs(fe).max() < 1e-10 * G_PA
    assert abs(es.energy(st)) < 1e-10 * G_PA
    # a non-homogeneous deformation, then rotated: element forces rotate with it
    st1 = _random_state(x, rng, 0.05)
    st2 = State.initial(x, 0)
    st2.u_um[:] = st1.x_um @ Q.T - x
    f1 = es.evaluate(st1)[0].reshape(len(conn), -1, 3)
    f2 = es.evaluate(st2)[0].reshape(len(conn), -1, 3)
    np.testing.assert_allclose(f2, f1 @ Q.T, atol=1e-10 * np.abs(f1).max())
    assert es.energy(st2) == pytest.approx(es.energy(st1), rel=1e-10)


def _boundary_loads(x, conn, edge_mid, P, kind, lengths):
    """Consistent nodal loads of the constant traction t = P N on every face of the box.

    tri3: t A / 3 to each corner; tri6: nothing to corners, t A / 3 to each mid-edge node.
    Also returns the summed load of each face (should be P N A_face).
    """
    faces = np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]])
    tri = np.sort(conn[:, :4][:, faces].reshape(-1, 3), axis=1)
    uniq, counts = np.unique(tri, axis=0, return_counts=True)
    bnd = uniq[counts == 1]
    f = np.zeros(x.shape)
    per_face = {}
    for axis in range(3):
        for side, value in ((-1, 0.0), (1, lengths[axis])):
            on = np.all(np.isclose(x[bnd][:, :, axis], value), axis=1)
            tris = bnd[on]
            N = np.zeros(3)
            N[axis] = side
            t = P @ N
            A = 0.5 * np.linalg.norm(np.cross(x[tris[:, 1]] - x[tris[:, 0]], x[tris[:, 2]] - x[tris[:, 0]]), axis=1)
            if kind == "tet4":
                targets = tris
            else:
                targets = np.array([[edge_mid[(a, b)], edge_mid[(b, c)], edge_mid[(a, c)]] for a, b, c in tris])
            face_f = np.zeros(x.shape)
            np.add.at(face_f, targets.ravel(), np.repeat(A / 3.0, 3)[:, None] * t)
            f += face_f
            per_face[(axis, side)] = (face_f.sum(axis=0), t * A.sum())
    return f, per_face


@pytest.mark.parametrize("kind", ["tet4", "tet10"])
def test_patch_test_affine_field(kind):
    lengths = (1.0, 0.8, 1.2)
    x, conn = box_tet4(2, lengths)
    edge_mid = None
    if kind == "tet10":
        x, conn, edge_mid = to_tet10(x, conn)
    es, dm = make_set(x, conn)
    Fh = np.array([[1.2, 0.1, -0.05], [0.08, 0.9, 0.12], [0.0, -0.1, 1.1]])
    st = State.initial(x, 0)
    st.u_um[:] = (x - 0.3) @ Fh.T - (x - 0.3)
    np.testing.assert_allclose(es.deformation_gradient(st), np.broadcast_to(Fh, (len(conn), es.dV_um3.shape[1], 3, 3)), atol=1e-13)
    P = NeoHookean(G_PA, K_PA).first_piola(Fh)
    f = np.zeros(dm.n_dofs)
    np.add.at(f, es.dofs, es.evaluate(st)[0])
    f = f.reshape(-1, 3)
    f_expected, per_face = _boundary_loads(x, conn, edge_mid, P, kind, lengths)
    tol = 1e-11 * np.abs(P).max()
    interior = np.all((x > 1e-9) & (x < np.array(lengths) - 1e-9), axis=1)
    assert interior.sum() > 0
    assert np.abs(f[interior]).max() < tol  # interior nodes: zero residual
    np.testing.assert_allclose(f, f_expected, atol=tol)  # boundary: consistent loads of t = P N
    for (axis, side), (summed, closed) in per_face.items():
        np.testing.assert_allclose(summed, closed, atol=tol)  # per face: P N A
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=tol)


def test_outputs_of_homogeneous_stretch():
    x, conn = box_tet4(1)
    x, conn, _ = to_tet10(x, conn)
    es, _ = make_set(x, conn)
    st = State.initial(x, 0)
    l = np.array([1.3, 0.9, 0.8])
    st.u_um[:] = x * (l - 1)
    out = es.outputs(st)
    np.testing.assert_allclose(out["log_strain_max"], np.log(1.3), rtol=1e-12)
    np.testing.assert_allclose(out["log_strain_min"], np.log(0.8), rtol=1e-12)
    np.testing.assert_allclose(out["volume_ratio"], l.prod(), rtol=1e-12)
    np.testing.assert_allclose(out["volume_ratio_min"], l.prod(), rtol=1e-12)
    assert out["reference_volume_um3"].sum() == pytest.approx(1.0, rel=1e-12)
    W = NeoHookean(G_PA, K_PA).energy_density(np.diag(l))
    assert es.energy(st) == pytest.approx(W * 1.0, rel=1e-12)


def test_admissible_and_bad_input():
    x, conn = box_tet4(1)
    es, dm = make_set(x, conn)
    st = State.initial(x, 0)
    assert es.admissible(st)
    st.u_um[0] = [2.0, 2.0, 2.0]  # drags the corner through the cube: inverts elements
    assert not es.admissible(st)
    st.u_um[:] = -x  # everything collapsed onto one point: NaN results, no exception
    assert not es.admissible(st)
    fe, ke = es.evaluate(st)
    assert not np.all(np.isfinite(fe)) and np.isnan(es.energy(st))
    bad = conn.copy()
    bad[0] = bad[0][[0, 2, 1, 3]]
    with pytest.raises(ValueError, match="det J0 <= 0"):
        make_set(x, bad)
    with pytest.raises(ValueError, match="conn must have shape"):
        make_set(x, conn[:, :3])
    with pytest.raises(ValueError, match="outside"):
        make_set(x[:4], conn)
    with pytest.raises(ValueError, match="solid_element_dofs"):
        SolidElementSet("c", conn, x, dm.solid_element_dofs(conn)[:, :6], G_PA, K_PA)
    with pytest.raises(ValueError, match="shear_modulus_Pa"):
        make_set(x, conn, G=0.0)


# ---- through the Newton solver --------------------------------------------------------------

from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions


def uniaxial_stress_closed_form(l, G=G_PA, K=K_PA):
    """Lateral stretch m and nominal stress P11 of uniaxial stress F = diag(l, m, m) for
    W = G/2 (I1bar - 3) + K/2 (J - 1)^2: P22 = a m + b / m = 0 and P11 = a l + b / l with
    J = l m^2, a = G J^(-2/3), b = K J (J - 1) - a (l^2 + 2 m^2) / 3 (test_materials)."""
    from scipy.optimize import brentq

    def parts(m):
        J = l * m * m
        a = G * J ** (-2.0 / 3.0)
        return a, K * J * (J - 1.0) - a * (l * l + 2 * m * m) / 3.0

    m = brentq(lambda m: parts(m)[0] * m + parts(m)[1] / m, 0.2, 3.0, xtol=1e-15)
    a, b = parts(m)
    return m, a * l + b / l


def _nodes_at(x, axis, value):
    return np.nonzero(np.isclose(x[:, axis], value))[0]


@pytest.mark.parametrize("kind", ["tet4", "tet10"])
def test_solver_uniaxial_stretch_of_block(kind):
    """Cube [0,1]^3 on symmetry planes X=0, Y=0, Z=0, face X=1 moved to stretch 1.5, lateral faces free.

    Homogeneous F = diag(l, m, m) with P22 = a m + b / m = 0 and P11 = a l + b / l, where J = l m^2,
    a = G J^(-2/3), b = K J (J - 1) - a (l^2 + 2 m^2) / 3 (test_materials); the reaction on X = 1 is P11 * 1 um^2.
    """
    x, conn = box_tet4(2)
    if kind == "tet10":
        x, conn, _ = to_tet10(x, conn)
    es, dm = make_set(x, conn)
    l = 1.5
    sym = [3 * _nodes_at(x, ax, 0.0) + ax for ax in range(3)]
    pulled = 3 * _nodes_at(x, 0, 1.0)
    step = LoadStep("stretch", dirichlet=[Dirichlet(np.concatenate(sym), 0.0), Dirichlet(pulled, l - 1.0)], n_increments=4)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-10))
    m, P11 = uniaxial_stress_closed_form(l)
    assert result.reaction(pulled).sum() == pytest.approx(P11, rel=1e-8)
    u = result.state.u_um
    np.testing.assert_allclose(u[_nodes_at(x, 1, 1.0), 1], m - 1.0, rtol=1e-8)
    np.testing.assert_allclose(u[_nodes_at(x, 2, 1.0), 2], m - 1.0, rtol=1e-8)
    out = es.outputs(result.state)
    np.testing.assert_allclose(out["volume_ratio"], l * m * m, rtol=1e-8)
    np.testing.assert_allclose(out["log_strain_max"], np.log(l), rtol=1e-8)


def test_krylov_linear_solver_gives_the_direct_solvers_result_under_a_plate():
    """Tet10 cube on symmetry planes pressed 30% by a frictionless plate on Z = 1, then stretched
    in x: "pardiso-krylov" (GMRES on an earlier factorisation) must reach the same state and plate
    force as "pardiso" to the Newton tolerance, and must have solved some systems without factorising."""
    from endopipe.fem.contact import RigidPlane

    x, conn = box_tet4(3)
    x, conn, _ = to_tet10(x, conn)
    es, dm = make_set(x, conn)
    sym = Dirichlet(np.concatenate([3 * _nodes_at(x, ax, 0.0) + ax for ax in range(3)]), 0.0)
    top = _nodes_at(x, 2, 1.0)
    steps = [LoadStep("press", dirichlet=[sym], contacts=[RigidPlane("plate", top, 2, -1, 1.0, 0.7)], n_increments=4),
             LoadStep("stretch", dirichlet=[sym, Dirichlet(3 * _nodes_at(x, 0, 1.0), 0.2)],
                      contacts=[RigidPlane("plate", top, 2, -1, 0.7, 0.7)], n_increments=3)]
    results = {name: solve([es], dm, State.initial(x, 0), steps, SolverOptions(linear_solver=name))
               for name in ("pardiso", "pardiso-krylov")}
    direct, krylov = results["pardiso"], results["pardiso-krylov"]
    assert krylov.timing["factorisations"] < krylov.timing["linear_solves"]
    scale = np.abs(direct.state.u_um).max()
    np.testing.assert_allclose(krylov.state.u_um, direct.state.u_um, rtol=0, atol=1e-6 * scale)
    f_direct, f_krylov = direct.reaction(3 * top + 2).sum(), krylov.reaction(3 * top + 2).sum()
    assert f_direct < 0 and f_krylov == pytest.approx(f_direct, rel=1e-6)


def _bending_reaction(cells, kind, K_over_G, deflection_um=0.05, length_um=8.0):
    """Beam [0, 8] x [0, 1] x [0, 1] um clamped at X = 0, end face X = 8 moved by 0.05 um in z: reaction (pN)."""
    x, conn = box_tet4(cells, (length_um, 1.0, 1.0))
    if kind == "tet10":
        x, conn, _ = to_tet10(x, conn)
    es, dm = make_set(x, conn, G=G_PA, K=G_PA * K_over_G)
    clamp = dm.translation_dofs(_nodes_at(x, 0, 0.0)).ravel()
    tip_z = 3 * _nodes_at(x, 0, length_um) + 2
    step = LoadStep("bend", dirichlet=[Dirichlet(clamp, 0.0), Dirichlet(tip_z, deflection_um)], n_increments=1)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu"))
    return float(result.reaction(tip_z).sum())


def _timoshenko_cantilever_pN(K_over_G, deflection_um=0.05, length_um=8.0):
    """Tip force of a cantilever of unit square section whose free end (rotation free) deflects
    by d: P = d / (L^3 / (3 E I) + L / (kappa G A)), I = 1/12 um^4, A = 1 um^2, Cowper's shear
    coefficient kappa = 10 (1 + nu) / (12 + 11 nu) of a rectangle (Timoshenko & Gere)."""
    G = G_PA
    K = G * K_over_G
    E, nu = 9 * K * G / (3 * K + G), (3 * K - 2 * G) / (2 * (3 * K + G))
    kappa = 10 * (1 + nu) / (12 + 11 * nu)
    return deflection_um / (length_um**3 / (3 * E / 12.0) + length_um / (kappa * G))


@pytest.mark.parametrize("K_over_G", [K_PA / G_PA, 1000.0])
def test_linear_tet_locking_in_bending(K_over_G):
    """Nearly incompressible cantilever, L/h = 8 (K/G = 16.3 as the paper's cytoplasm, and 1000),
    the same 24 x 3 x 3-cell mesh with tet4 and tet10, against Timoshenko's closed form.

    Measured (reaction force error vs the closed form): K/G = 16.3: tet4 +168%, tet10 +3.5%;
    K/G = 1000: tet4 +3600%, tet10 +5.1%.  The tet10 error is mostly the clamp: the 3D root also
    holds the section's Poisson contraction, which beam theory leaves free (on 16 x 2 x 2 cells
    tet10 is +4.8% / +7.6%, so the mesh part shrinks with h).
    """
    closed = _timoshenko_cantilever_pN(K_over_G)
    err4 = _bending_reaction((24, 3, 3), "tet4", K_over_G) / closed - 1.0
    err10 = _bending_reaction((24, 3, 3), "tet10", K_over_G) / closed - 1.0
    print(f"K/G = {K_over_G:.1f}: closed form {closed:.5f} pN, tet4 error {err4:+.3f}, tet10 error {err10:+.3f}")
    assert err4 > 1.0  # linear tetrahedra lock: more than twice too stiff
    assert 0.0 < err10 < 0.06  # the clamped root can only stiffen the beam


def test_block_pressed_by_a_frictionless_rigid_plate():
    """Cube [0,1]^3 on the symmetry planes X=0, Y=0, Z=0; a frictionless rigid plate comes down
    on Z = 1 from above (Z = 1.2, not touching) to Z = 0.7.  The contact must switch on when the
    plate reaches the block and then give homogeneous uniaxial compression, F = diag(m, m, l)
    with l = 0.7, m from P11 = 0, and plate force P33 * 1 um^2 (same closed form as above)."""
    from endopipe.fem.contact import RigidPlane, plane_force

    x, conn = box_tet4(2)
    x, conn, _ = to_tet10(x, conn)
    es, dm = make_set(x, conn)
    sym = [3 * _nodes_at(x, ax, 0.0) + ax for ax in range(3)]
    top = _nodes_at(x, 2, 1.0)
    plate = RigidPlane("plate", top, axis=2, side=-1, start_um=1.2, end_um=0.7)
    forces = []
    step = LoadStep("press", dirichlet=[Dirichlet(np.concatenate(sym), 0.0)], contacts=[plate], n_increments=5)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-10),
                   on_increment=lambda rec, s, r: forces.append((plate.position(rec["load_fraction"]), plane_force(r, plate)[2])))
    l = 0.7
    m, P33 = uniaxial_stress_closed_form(l)  # P33 < 0: compression
    assert plane_force(result, plate)[2] == pytest.approx(P33, rel=1e-8)
    np.testing.assert_allclose(result.state.x_um[top, 2], l, atol=1e-12)
    np.testing.assert_allclose(result.state.u_um[_nodes_at(x, 0, 1.0), 0], m - 1.0, rtol=1e-8)
    # no force before the plate reaches the block
    assert all(f == 0.0 for z, f in forces if z > 1.0 + 1e-12)
    assert len(result.contact_active["plate"]) == len(top)
