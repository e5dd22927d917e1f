"""Incompressible neo-Hookean membrane triangles: derivatives and closed forms."""
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from endopipe.fem.elements.membrane import MembraneElementSet
from endopipe.fem.elements.quadrature import shape_functions, tri_rule
from endopipe.fem.state import DofMap, State

CM = (0.33e6, 0.01)  # cell membrane: G (Pa), thickness (um); SPEC Table "Surface layers"
AC = (0.67e3, 0.2)  # actin cortex
TRI_EDGES = [(0, 1), (1, 2), (2, 0)]


# ---- meshes --------------------------------------------------------------------------------


def rect_tri3(nx, ny, Lx, Ly):
    xs, ys = np.linspace(0, Lx, nx + 1), np.linspace(0, Ly, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    x = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], -1)
    idx = np.arange(X.size).reshape(nx + 1, ny + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    conn = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)])
    return x, conn


def to_tri6(x, conn, project=None):
    e = np.sort(conn[:, TRI_EDGES].reshape(-1, 2), axis=1)
    uniq, inv = np.unique(e, axis=0, return_inverse=True)
    mid = 0.5 * (x[uniq[:, 0]] + x[uniq[:, 1]])
    if project is not None:
        mid = project(mid)
    return np.concatenate([x, mid]), np.concatenate([conn, len(x) + inv.reshape(-1, 3)], axis=1)


def icosphere(radius, n_refine, quadratic=True):
    """Triangulated sphere (outward-oriented), vertices and mid-edge nodes on the sphere."""
    phi = (1 + 5**0.5) / 2
    v = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            v += [(0, s1, s2 * phi), (s1, s2 * phi, 0), (s2 * phi, 0, s1)]
    x = np.array(v, float)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    conn = ConvexHull(x).simplices
    for _ in range(n_refine):
        x, c6 = to_tri6(x, conn, lambda p: p / np.linalg.norm(p, axis=1, keepdims=True))
        a, b, c, ab, bc, ca = c6.T
        conn = np.concatenate([np.stack(t, -1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    X = x[conn]
    out = np.einsum("ei,ei->e", np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), X[:, 0]) > 0
    conn[~out] = conn[~out][:, [0, 2, 1]]
    if quadratic:
        x, conn = to_tri6(x, conn, lambda p: p / np.linalg.norm(p, axis=1, keepdims=True))
    return radius * x, conn


def make_set(x, conn, layers=(CM,), **kw):
    dm = DofMap(len(x), [])
    return MembraneElementSet("cm", conn, x, dm.solid_element_dofs(conn), list(layers), **kw), dm


def assembled_f(es, state, n):
    f = np.zeros(n)
    np.add.at(f, es.dofs, es.evaluate(state)[0])
    return f


def tangent_and_force_with_differences(es, st, n, h=1e-6):
    """Assembled K and f at `st`, and their central differences (of f and of the energy)."""
    fe, ke = es.evaluate(st)
    f = np.zeros(n)
    np.add.at(f, es.dofs, fe)
    K = np.zeros((n, n))
    np.add.at(K, (es.dofs[:, :, None], es.dofs[:, None, :]), ke)
    K_fd, f_fd = np.zeros((n, n)), np.zeros(n)
    for d in range(n):
        du = np.zeros(n)
        du[d] = h
        sp, sm = st.updated(du), st.updated(-du)
        K_fd[:, d] = (assembled_f(es, sp, n) - assembled_f(es, sm, n)) / (2 * h)
        f_fd[d] = (es.energy(sp) - es.energy(sm)) / (2 * h)
    return K, K_fd, f, f_fd


def deformed(x, Fh, rng=None, amp=0.0):
    st = State.initial(x, 0)
    st.u_um[:] = x @ Fh.T - x
    if rng is not None:
        st.u_um += amp * rng.standard_normal(x.shape)
    return st


def rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


STRETCH_SHEAR = np.array([[1.3, 0.4, 0.1], [0.1, 0.9, 0.2], [0.05, -0.2, 1.1]])


def _mesh(case):
    if case == "tri3":
        x, conn = rect_tri3(2, 2, 1.0, 0.8)
    elif case == "tri6":
        x, conn = to_tri6(*rect_tri3(2, 1, 1.0, 0.8))
    else:  # curved tri6: the icosahedron with mid-edge nodes on the sphere
        x, conn = icosphere(1.5, 0)
    return x, conn


# ---- derivatives -----------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["tri3", "tri6", "curved_tri6"])
@pytest.mark.parametrize("Fh", [np.diag([1.4, 1.2, 1.0]), STRETCH_SHEAR], ids=["stretched", "sheared"])
def test_tangent_and_residual_vs_finite_differences(case, Fh):
    rng = np.random.default_rng(2)
    x, conn = _mesh(case)
    es, dm = make_set(x, conn, layers=[CM, AC])
    st = deformed(x, Fh, rng, 0.03)
    assert es.admissible(st)
    K, K_fd, f, f_fd = tangent_and_force_with_differences(es, st, dm.n_dofs)
    assert np.abs(K - K_fd).max() < 1e-6 * np.abs(K).max()
    assert np.abs(K - K.T).max() < 1e-10 * np.abs(K).max()
    assert np.abs(f - f_fd).max() < 1e-6 * np.abs(f).max()


def test_membrane_stress_and_tangent_pointwise():
    """P = dW/dF and A = dP/dF by central differences, A major-symmetric, P(QF) = Q P(F)."""
    x, conn = rect_tri3(1, 1, 1.0, 1.0)
    es, _ = make_set(x, conn, layers=[CM, AC])
    rng = np.random.default_rng(8)
    F = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]) + 0.3 * rng.standard_normal((5, 3, 2))
    P, A = es.stress_and_tangent(F)
    h = 1e-6
    P_fd, A_fd = np.zeros_like(P), np.zeros_like(A)
    for k in range(3):
        for b in range(2):
            d = np.zeros((3, 2))
            d[k, b] = h
            P_fd[:, k, b] = (es.energy_density(F + d) - es.energy_density(F - d)) / (2 * h)
            A_fd[..., k, b] = (es.stress_and_tangent(F + d)[0] - es.stress_and_tangent(F - d)[0]) / (2 * h)
    assert np.abs(P - P_fd).max() < 1e-7 * np.abs(P).max()
    assert np.abs(A - A_fd).max() < 1e-7 * np.abs(A).max()
    np.testing.assert_allclose(A, A.transpose(0, 3, 4, 1, 2), atol=1e-12 * np.abs(A).max())
    Q = rotation(rng)
    np.testing.assert_allclose(es.stress_and_tangent(Q @ F)[0], Q @ P, atol=1e-10 * np.abs(P).max())


def test_rigid_motion_gives_zero_force_and_rotated_forces():
    rng = np.random.default_rng(4)
    x, conn = icosphere(2.0, 1)
    es, dm = make_set(x, conn)
    Q = rotation(rng)
    st = State.initial(x, 0)
    st.u_um[:] = x @ Q.T + 0.7 - x
    fe = es.evaluate(st)[0]
    mu_t = CM[0] * CM[1]
    assert np.abs(fe).max() < 1e-10 * mu_t and abs(es.energy(st)) < 1e-10 * mu_t
    st1 = deformed(x, STRETCH_SHEAR, rng, 0.02)
    st2 = State.initial(x, 0)
    st2.u_um[:] = st1.x_um @ Q.T - x
    f1 = es.evaluate(st1)[0].reshape(len(conn), -1, 3)
    f2 = es.evaluate(st2)[0].reshape(len(conn), -1, 3)
    np.testing.assert_allclose(f2, f1 @ Q.T, atol=1e-10 * np.abs(f1).max())


def test_reference_area_of_curved_tri6_sphere():
    """tri6 on a sphere of radius R: area -> 4 pi R^2 with the mesh (error ~h^4 for the curved map)."""
    R = 3.0
    errors = []
    for n_ref in (1, 2):
        x, conn = icosphere(R, n_ref)
        es, _ = make_set(x, conn, quadrature_degree=4)
        errors.append(abs(es.reference_area_um2.sum() / (4 * np.pi * R**2) - 1))
    assert errors[1] < 2e-4 and errors[1] < errors[0] / 8


# ---- closed forms ---------------------------------------------------------------------------


def _edge_sum(f, x, axis, value):
    on = np.isclose(x[:, axis], value)
    return f[on].sum(axis=0), on


@pytest.mark.parametrize("quadratic", [False, True])
@pytest.mark.parametrize("stretch", [1.1, 1.5])
def test_equibiaxial_stretch_of_flat_sheet(quadratic, stretch):
    """x = l X, y = l Y: W = mu_t/2 (2 l^2 + l^-4 - 3); T = (1/l) dW/dl1 = mu_t (1 - l^-6) per current length.

    The x-forces on the edge X = Lx sum to T times its current length l Ly.
    """
    Lx, Ly = 2.0, 1.5
    x, conn = rect_tri3(4, 3, Lx, Ly)
    if quadratic:
        x, conn = to_tri6(x, conn)
    layers = [CM, AC]
    es, dm = make_set(x, conn, layers=layers)
    l = stretch
    st = deformed(x, np.diag([l, l, 1.0]))
    f = assembled_f(es, st, dm.n_dofs).reshape(-1, 3)
    mu_t = sum(G * t for G, t in layers)
    T = mu_t * (1 - l**-6)
    # the traction on the edge X = Lx is along x only, on Y = Ly along y only, so the corner
    # nodes shared by both edges do not mix the two sums
    right, _ = _edge_sum(f, x, 0, Lx)
    top, _ = _edge_sum(f, x, 1, Ly)
    assert right[0] == pytest.approx(T * l * Ly, rel=1e-12)
    assert top[1] == pytest.approx(T * l * Lx, rel=1e-12)
    interior = (x[:, 0] > 1e-9) & (x[:, 0] < Lx - 1e-9) & (x[:, 1] > 1e-9) & (x[:, 1] < Ly - 1e-9)
    assert np.abs(f[interior]).max() < 1e-10 * mu_t
    assert np.abs(f[:, 2]).max() < 1e-12 * mu_t and np.abs(f.sum(axis=0)).max() < 1e-10 * mu_t
    out = es.outputs(st)
    np.testing.assert_allclose(out["tension_pN_per_um"], T, rtol=1e-12)
    np.testing.assert_allclose(out["areal_stretch"], l * l, rtol=1e-12)
    assert es.energy(st) == pytest.approx(Lx * Ly * mu_t / 2 * (2 * l**2 + l**-4 - 3), rel=1e-12)


@pytest.mark.parametrize("quadratic", [False, True])
@pytest.mark.parametrize("stretch", [1.2, 2.0])
def test_uniaxial_strip_with_free_lateral_contraction(quadratic, stretch):
    """Lateral stretch m free: dW/dm = mu_t (m - l^-2 m^-3) = 0 gives m = l^-1/2; then the force per
    reference width is dW/dl = mu_t (l - l^-3 m^-2) = mu_t (l - l^-2), and the lateral edges are free."""
    Lx, Ly = 3.0, 1.0
    x, conn = rect_tri3(6, 2, Lx, Ly)
    if quadratic:
        x, conn = to_tri6(x, conn)
    es, dm = make_set(x, conn)
    l = stretch
    st = deformed(x, np.diag([l, l**-0.5, 1.0]))
    f = assembled_f(es, st, dm.n_dofs).reshape(-1, 3)
    mu_t = CM[0] * CM[1]
    right, _ = _edge_sum(f, x, 0, Lx)
    left, _ = _edge_sum(f, x, 0, 0.0)
    assert right[0] == pytest.approx(mu_t * (l - l**-2) * Ly, rel=1e-12)
    assert left[0] == pytest.approx(-mu_t * (l - l**-2) * Ly, rel=1e-12)
    not_loaded = ~np.isclose(x[:, 0], 0.0) & ~np.isclose(x[:, 0], Lx)
    assert np.abs(f[not_loaded]).max() < 1e-10 * mu_t  # lateral edges and interior free
    assert np.abs(f[:, 1]).max() < 1e-10 * mu_t
    out = es.outputs(st)
    np.testing.assert_allclose(out["principal_stretches"], np.broadcast_to([l**-0.5, l], out["principal_stretches"].shape), rtol=1e-12)
    np.testing.assert_allclose(out["tension_pN_per_um"][..., 0], 0.0, atol=1e-10 * mu_t)
    np.testing.assert_allclose(out["tension_pN_per_um"][..., 1], mu_t * (l**1.5 - l**-1.5), rtol=1e-12)
    np.testing.assert_allclose(out["thickness_stretch"], l**-0.5, rtol=1e-12)


def _enclosed_volume(es, state):
    """V = 1/3 int x . n da over the closed surface, by the element quadrature (current config)."""
    _, dN = shape_functions(es.kind, es.qp_ref)
    x = state.x_um[es.conn]
    t = np.einsum("eai,qaj->eqij", x, dN)
    xq = np.einsum("eai,qa->eqi", x, shape_functions(es.kind, es.qp_ref)[0])
    nda = np.cross(t[..., 0], t[..., 1])
    return float(np.sum(np.einsum("eqi,eqi->eq", xq, nda) * es.qw_ref) / 3.0)


@pytest.mark.parametrize("stretch", [1.05, 1.3])
def test_inflated_sphere_laplace(stretch):
    """Sphere of radius R inflated to r = l R: p = (dE/dr) / (dV/dr) = 2 T / r with T = mu_t (1 - l^-6)."""
    R = 3.7
    x, conn = icosphere(R, 2)
    es, dm = make_set(x, conn, layers=[CM, AC], quadrature_degree=4)
    mu_t = es.mu_t_pN_per_um

    def state_at(r):
        st = State.initial(x, 0)
        st.u_um[:] = x * (r / R - 1)
        return st

    r, h = stretch * R, 1e-5
    dE = (es.energy(state_at(r + h)) - es.energy(state_at(r - h))) / (2 * h)
    dV = (_enclosed_volume(es, state_at(r + h)) - _enclosed_volume(es, state_at(r - h))) / (2 * h)
    p = dE / dV
    p_laplace = 2 * mu_t * (1 - stretch**-6) / r
    assert p == pytest.approx(p_laplace, rel=1e-4)
    assert _enclosed_volume(es, state_at(R)) == pytest.approx(4 / 3 * np.pi * R**3, rel=5e-4)
    # the nodal forces are the same energy derivative: sum_a f_a . x_a / r = dE/dr
    st = state_at(r)
    f = assembled_f(es, st, dm.n_dofs).reshape(-1, 3)
    assert np.sum(f * st.x_um) / r == pytest.approx(dE, rel=1e-7)


def test_admissible_and_bad_input():
    x, conn = rect_tri3(1, 1, 1.0, 1.0)
    es, dm = make_set(x, conn)
    st = State.initial(x, 0)
    assert es.admissible(st)
    st.u_um[:, 1] = -x[:, 1]  # flatten onto a line: det C = 0
    assert not es.admissible(st)
    with pytest.raises(ValueError, match="layers"):
        make_set(x, conn, layers=[])
    with pytest.raises(ValueError, match="thickness_um > 0"):
        make_set(x, conn, layers=[(1e3, -0.1)])
    with pytest.raises(ValueError, match="degenerate"):
        x2 = x.copy()
        x2[:, 1] = 0.0
        make_set(x2, conn)
    with pytest.raises(ValueError, match="conn must have shape"):
        make_set(x, conn[:, :2])
    assert len(tri_rule(2)[1]) == 3


from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions


@pytest.mark.parametrize("quadratic", [False, True])
def test_solver_uniaxial_strip(quadratic):
    """Strip 3 x 1 um pulled to stretch 1.8 in x (z held, one node fixed in y), lateral edges free:
    the solver must find m = l^-1/2 and the reaction mu_t (l - l^-2) Ly (closed form above)."""
    Lx, Ly, l = 3.0, 1.0, 1.8
    x, conn = rect_tri3(6, 2, Lx, Ly)
    if quadratic:
        x, conn = to_tri6(x, conn)
    es, dm = make_set(x, conn, layers=[CM, AC])
    left = np.nonzero(np.isclose(x[:, 0], 0.0))[0]
    right = np.nonzero(np.isclose(x[:, 0], Lx))[0]
    z = 3 * np.arange(len(x)) + 2
    bcs = [Dirichlet(z, 0.0), Dirichlet(3 * left, 0.0), Dirichlet([3 * left[0] + 1], 0.0), Dirichlet(3 * right, (l - 1) * Lx)]
    result = solve([es], dm, State.initial(x, 0), [LoadStep("pull", dirichlet=bcs, n_increments=4)],
                   SolverOptions(linear_solver="superlu", rtol=1e-10))
    mu_t = es.mu_t_pN_per_um
    assert result.reaction(3 * right).sum() == pytest.approx(mu_t * (l - l**-2) * Ly, rel=1e-8)
    y = result.state.x_um[:, 1]
    width = y[np.isclose(x[:, 1], Ly)] - y[np.isclose(x[:, 1], 0.0)]
    np.testing.assert_allclose(width, l**-0.5 * Ly, rtol=1e-8)


# ---- wrinkling (tension-field) membrane --------------------------------------------------------

WRINKLED = np.diag([1.25, 0.8, 1.0])  # stretched in x, compressed in y: c1 c2^2 = 1.5625 * 0.4096 < 1
SLACK = np.diag([0.9, 0.85, 1.0])
TAUT = np.diag([1.2, 1.1, 1.0])


@pytest.mark.parametrize("Fh", [WRINKLED, TAUT, SLACK], ids=["wrinkled", "taut", "slack"])
@pytest.mark.parametrize("case", ["tri3", "tri6"])
def test_wrinkling_membrane_tangent_and_energy_gradient(case, Fh):
    """Relaxed energy: tangent vs central differences of the residual, residual vs differences
    of the energy, at wrinkled, taut and slack states (small random noise keeps the states)."""
    rng = np.random.default_rng(5)
    x, conn = _mesh(case)
    es, dm = make_set(x, conn, layers=[CM], wrinkling=True)
    st = deformed(x, Fh, rng, 0.005)
    K, K_fd, f, f_fd = tangent_and_force_with_differences(es, st, dm.n_dofs)
    scale = max(np.abs(K).max(), 1e-12)
    assert np.abs(K - K_fd).max() < 1e-5 * max(scale, CM[0] * CM[1])
    assert np.abs(f - f_fd).max() < 1e-5 * max(np.abs(f).max(), CM[0] * CM[1])
    if Fh is SLACK:
        assert np.abs(f).max() == 0.0 and np.abs(K).max() == 0.0


def test_tension_state_output_names_the_branch_of_the_relaxed_energy():
    """outputs()["tension_state"]: 0 taut, 1 wrinkled, 2 slack at every point of the three
    homogeneous states above (c1 c2^2 = 2.11 and 0.64, c1 = 0.81); 0 everywhere for the plain
    law, which has no branches."""
    x, conn = _mesh("tri6")
    es, _ = make_set(x, conn, layers=[CM], wrinkling=True)
    plain, _ = make_set(x, conn, layers=[CM])
    for Fh, expected in ((TAUT, 0), (WRINKLED, 1), (SLACK, 2)):
        st = deformed(x, Fh)
        np.testing.assert_array_equal(es.outputs(st)["tension_state"], expected)
        np.testing.assert_array_equal(plain.outputs(st)["tension_state"], 0)


def test_wrinkled_strip_carries_the_uniaxial_tension_only():
    """A sheet stretched l = 1.25 in x and held at width 0.8 (narrower than its natural width
    l^-1/2 = 0.894) is wrinkled: the x force is that of free uniaxial tension,
    mu_t (l - l^-2) Ly, and the y force is zero; the plain law instead pushes back in y."""
    l, width = 1.25, 0.8
    x, conn = rect_tri3(4, 2, 1.0, 1.0)
    es, dm = make_set(x, conn, layers=[CM], wrinkling=True)
    st = deformed(x, np.diag([l, width, 1.0]))
    f = assembled_f(es, st, dm.n_dofs).reshape(-1, 3)
    mu_t = CM[0] * CM[1]
    right = np.isclose(x[:, 0], 1.0)
    top = np.isclose(x[:, 1], 1.0)
    assert f[right, 0].sum() == pytest.approx(mu_t * (l - l**-2) * 1.0, rel=1e-10)
    assert np.abs(f[top, 1].sum()) < 1e-9 * mu_t
    plain, _ = make_set(x, conn, layers=[CM])
    assert assembled_f(plain, st, dm.n_dofs).reshape(-1, 3)[top, 1].sum() < -0.1 * mu_t


def test_wrinkling_membrane_is_stress_free_at_the_reference_state():
    """Round-off around C = I must not send points into the wrinkled branch (which divides by
    c1 - c2): the undeformed, rotated and translated sheet has zero force and a finite tangent."""
    rng = np.random.default_rng(3)
    x, conn = icosphere(1.5, 1)
    es, dm = make_set(x, conn, layers=[CM], wrinkling=True)
    st = State.initial(x, 0)
    Q = rotation(rng)
    st.u_um[:] = x @ Q.T - x + np.array([10.0, -3.0, 7.0])
    fe, ke = es.evaluate(st)
    assert np.abs(fe).max() < 1e-9 * CM[0] * CM[1]
    assert np.all(np.isfinite(ke))
