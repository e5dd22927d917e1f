"""Flat shear (paper 2.4.1, 3.5): the kinematics of the shear step, closed-form shear forces of the
slab (continuum, membrane), consistent lumping of the dome's uniform top traction, and an exact
homogeneous simple shear under that traction.  Units: um, pN, Pa (= pN/um^2).

Geometry: a regular hexagon of edge L (= circumradius, vertices at (+-L, 0)), thickness t; plan
area A = 3 sqrt(3) / 2 L^2 (405.95 um^2 at L = 12.5 um).  Its six side faces are L x t
rectangles whose in-plane directions make the angles theta = 0, 60, 120, 180, 240, 300 degrees
with x, so that sum cos^2 theta = 3 and sum sin^2 theta = 3.
"""
import copy
from types import SimpleNamespace

import numpy as np
import pytest

from endopipe.config import load_config
from endopipe.job.cases import run_case
from endopipe.job.cases.faces import face_node_weights_um2, top_face_traction_forces
from endopipe.frame.mesh import write_mesh
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce
from endopipe.job.run import solver_options
from endopipe.frame.topology import write_topology

THETAS = np.arange(6) * np.pi / 3  # side-face directions to x


# ---- shape functions and quadrature of our own (independent of endopipe.fem.elements) ---------------


def _gauss_triangle(n):
    """Collapsed Gauss-Legendre rule on the reference triangle (0,0), (1,0), (0,1): n^2 points,
    exact for polynomials of degree <= 2 n - 2."""
    s, w = np.polynomial.legendre.leggauss(n)
    s, w = 0.5 * (s + 1.0), 0.5 * w
    u, v = np.meshgrid(s, s, indexing="ij")
    pts = np.stack([u.ravel(), (v * (1.0 - u)).ravel()], axis=-1)
    return pts, (np.outer(w, w) * (1.0 - u)).ravel()


def _tri_shapes(nen, pts):
    """N (q, nen) and dN/d(xi, eta) (q, nen, 2); tri6 in VTK order: corners, then mid-edge nodes
    of the edges (0,1), (1,2), (2,0)."""
    xi, eta = pts[:, 0], pts[:, 1]
    l0 = 1.0 - xi - eta
    if nen == 3:
        n = np.stack([l0, xi, eta], -1)
        dn = np.broadcast_to(np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]]), (len(pts), 3, 2))
        return n, dn
    n = np.stack([l0 * (2 * l0 - 1), xi * (2 * xi - 1), eta * (2 * eta - 1), 4 * l0 * xi, 4 * xi * eta, 4 * eta * l0], -1)
    z = np.zeros_like(xi)
    d_xi = np.stack([1 - 4 * l0, 4 * xi - 1, z, 4 * (l0 - xi), 4 * eta, -4 * eta], -1)
    d_eta = np.stack([1 - 4 * l0, z, 4 * eta - 1, -4 * xi, 4 * xi, 4 * (l0 - eta)], -1)
    return n, np.stack([d_xi, d_eta], -1)


def _shape_integrals(x, tris, n_gauss=12):
    """int_face N_a dA for every node of the (isoparametric) surface triangles `tris` of the points x."""
    pts, wts = _gauss_triangle(n_gauss)
    n, dn = _tri_shapes(tris.shape[1], pts)
    g = np.einsum("qal,eai->eqil", dn, x[tris])
    da = np.linalg.norm(np.cross(g[..., 0], g[..., 1]), axis=-1) * wts
    return np.bincount(tris.ravel(), weights=np.einsum("qa,eq->ea", n, da).ravel(), minlength=len(x))


def _face(x, tris):
    """Stand-in for a model in `top_face_traction_forces`: the top face and the reference points."""

    def face_tris(name):
        if name != "top":
            raise KeyError(name)
        return tris

    return SimpleNamespace(face_tris=face_tris, state0=SimpleNamespace(x0_um=x))


def _to_tri6(x, tris, project=lambda p: p):
    """Mid-edge nodes (projected by `project`) appended to x; tri6 connectivity in VTK order."""
    edges = np.sort(tris[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 3, 2), axis=-1).reshape(-1, 2)
    uniq, inv = np.unique(edges, axis=0, return_inverse=True)
    mid = project(0.5 * (x[uniq[:, 0]] + x[uniq[:, 1]]))
    return np.vstack([x, mid]), np.hstack([tris, len(x) + inv.reshape(-1, 3)])


# ---- the coarse flat slab ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    """CI config on a coarse mesh (size_factor 3, tet10), the flat cell's topology and mesh."""
    d = tmp_path_factory.mktemp("shear")
    cfg = load_config("config/ci.yaml", {"mesh.size_factor": 3.0})
    write_topology("flat", cfg, d / "flat.json", d / "flat.png")
    write_mesh("flat", cfg, d / "flat.json", d / "flat.vtu", d / "flat.npz", d / "flat_q.json")
    geo = cfg["geometry"]["flat"]
    edge, t = geo["edge_um"], geo["thickness_um"]
    assert 1.5 * np.sqrt(3.0) * edge**2 == pytest.approx(405.95, abs=0.01)  # (12.5 um edge)
    return SimpleNamespace(cfg=cfg, mesh=load_mesh(d / "flat.npz"), topology=load_topology(d / "flat.json"),
                           edge=edge, t=t, area=1.5 * np.sqrt(3.0) * edge**2)


def _cfg(flat, homogeneous=False, **membrane):
    cfg = copy.deepcopy(flat.cfg)
    if homogeneous:  # nucleus of the cytoplasm's material: a homogeneous slab
        for key in ("shear_modulus_Pa", "bulk_modulus_Pa"):
            cfg["materials"]["nucleus"][key] = cfg["materials"]["cytoplasm"][key]
    cfg["materials"]["membrane"].update(membrane)
    return cfg


def _model(flat, cfg, variant, with_membrane=True, quadrature_degree=None):
    model = build_cell_model("flat", cfg, flat.mesh, flat.topology, variant, quadrature_degree=quadrature_degree)
    if not with_membrane:
        model.element_sets = [es for es in model.element_sets if es.name != "membrane"]
    assert [es.name for es in model.element_sets if es.name in ("cytoplasm", "nucleus")] == ["cytoplasm", "nucleus"]
    return model


def _options(cfg, model):
    return solver_options(cfg, lambda msg: None, model)


def _plate_shear(flat, cfg, model, gamma, n_increments=2):
    """run_case shear with `top_face: rigid_increment`: bottom fixed, the top face moved from its
    prestressed position as a rigid plate bonded to it, by (gamma t, 0, 0)."""
    cfg = copy.deepcopy(cfg)
    cfg["cases"]["flat"]["shear"].update(top_face="rigid_increment", top_displacement_fraction=gamma,
                                         n_increments=n_increments, prestress_increments=1)
    return run_case(model, "shear", cfg, _options(cfg, model))


# ---- 1. kinematics of the shear step ----------------------------------------------------------


def test_shear_step_moves_the_top_face_by_the_increment_from_the_prestressed_state(flat):
    """Paper 2.4.1: after the prestress the top face is moved in x by f t, with y and z free.

    Every top-face node's x displacement in the shear step is exactly f t measured from its
    prestressed position (the prestress contracts the top face in plane, by ~0.9 um here, and the
    shear step must not undo that).  y is free, and it moves: the six side membranes are sheared
    in their own planes by the top's x motion, and a side face at theta = +-60/120 degrees to x
    would lose its in-plane shear gamma cos(theta) if its top edge moved by -f t cot(theta) in y,
    i.e. +-f t / sqrt(3).  The membrane drives the top edge towards that position and the
    continuum and the top membrane hold it back, so |u_y| stays between 0 and f t / sqrt(3)
    (the faces parallel to x cannot relieve their shear by a y motion).  It is not small: the
    largest measured is ~0.40 f t (rms ~0.10 f t) on this mesh, so no 1% bound holds.  The top
    face's y and z are free DOFs: no reaction there.
    """
    cfg = _cfg(flat)
    assert cfg["cases"]["flat"]["shear"]["top_face"] == "x_increment"  # the default reading
    cfg["cases"]["flat"]["shear"].update(n_increments=2, prestress_increments=2)
    f, t = cfg["cases"]["flat"]["shear"]["top_displacement_fraction"], flat.t
    model = _model(flat, cfg, "no_MT")
    out = run_case(model, "shear", cfg, _options(cfg, model))
    top = model.face_nodes("top")
    pre, res = out.prestressed.state.u_um[top], out.result.state.u_um[top]
    assert np.abs(pre[:, 0]).max() > 0.1 * f * t  # the prestress moved the top face in x
    du = res - pre
    np.testing.assert_allclose(du[:, 0], f * t, rtol=0.0, atol=1e-9 * f * t)
    assert np.abs(du[:, 1]).max() < f * t / np.sqrt(3.0)
    assert out.curve[-1]["step"] == "shear" and out.curve[-1]["deformation"] == pytest.approx(f, rel=1e-9)
    force = abs(out.summary["shear_force_pN"])
    assert force > 0.0
    assert np.abs(out.result.residual[3 * top + 1]).max() < 1e-6 * force
    assert np.abs(out.result.residual[3 * top + 2]).max() < 1e-6 * force


# ---- 2. continuum-only slab: F = G gamma A -----------------------------------------------------


def test_continuum_slab_carries_G_gamma_A(flat):
    """A homogeneous neo-Hookean slab (no cytoskeleton, no membrane, nucleus of the cytoplasm's
    material), bottom fixed, top moved by gamma t in x (run_case, the paper's conditions: top y
    and z free): F = G gamma A.

    Simple shear u_x = gamma z has J = 1 and P_xz = G gamma exactly (neo-Hookean, any gamma), so
    an infinite slab carries G gamma A.  The free side faces cannot carry the traction simple
    shear puts on them, P n = G gamma n_x e_z (a z traction where the face normal has an x
    component); relieving it perturbs a strip about t wide along the faces, and its effect on
    the x force is at most G gamma per unit area of the strip weighted by n_x^2, i.e.
    |F / (G gamma A) - 1| <= sum(n_x^2) L t / A = 3 L t / A (4.6%).  Measured: F / (G gamma A)
    = 0.9986 at gamma = 0.15 on this mesh.
    """
    cfg = _cfg(flat, homogeneous=True)
    cfg["cases"]["flat"]["shear"].update(n_increments=2, prestress_increments=1)
    gamma = cfg["cases"]["flat"]["shear"]["top_displacement_fraction"]
    g = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"]
    model = _model(flat, cfg, "no_CSK", with_membrane=False)
    out = run_case(model, "shear", cfg, _options(cfg, model))
    ratio = out.summary["shear_force_pN"] / (g * gamma * flat.area)
    assert abs(ratio - 1.0) < 3.0 * flat.edge * flat.t / flat.area


# ---- 3. the membrane's share ------------------------------------------------------------------


def _side_membrane_force_per_length(mu_t, gamma, theta, wrinkling):
    """x force per unit length on the top edge of a side membrane (direction theta to x, height t)
    in the homogeneous state of a top edge moved by gamma t e_x (bottom and top edges held).

    In the face basis (e, n, z), e = (cos, sin, 0), the surface gradient has the columns
    F_e = (1, 0, 0), F_z = (a, b, 1), a = gamma cos(theta) (in-plane shear), b = gamma sin(theta)
    (the face tilts), C = [[1, a], [a, 1 + a^2 + b^2]], c = det C = 1 + b^2.
    Taut (W = mu_t/2 (tr C + 1/c - 3)): P_z = mu_t (F_z - (0, b, 1) / c^2), so
        f_x = mu_t gamma [cos^2 + sin^2 (1 - (1 + gamma^2 sin^2)^-2)]  ~ mu_t gamma cos^2.
    Wrinkled (tension field, W = mu_t/2 (c1 + 2 c1^-1/2 - 3), c1 the larger eigenvalue of C with
    eigenvector v): P = mu_t (1 - c1^-3/2) F v v^T, f_x = e_x . P_z ~ 3/4 mu_t gamma cos^2.
    """
    a, b = gamma * np.cos(theta), gamma * np.sin(theta)
    if not wrinkling:
        c = 1.0 + b * b
        return mu_t * gamma * (np.cos(theta) ** 2 + np.sin(theta) ** 2 * (1.0 - c**-2))
    f = np.array([[1.0, a], [0.0, b], [0.0, 1.0]])
    lam, vec = np.linalg.eigh(f.T @ f)
    c1, c2, v = lam[1], lam[0], vec[:, 1]
    assert c1 > 1.0 and c1 * c2 * c2 < 1.0  # the shear's compression wrinkles the face
    e_x = np.array([np.cos(theta), np.sin(theta), 0.0])
    return mu_t * (1.0 - c1**-1.5) * (e_x @ (f @ v)) * v[1]


@pytest.fixture(scope="module")
def continuum_plate_force(flat):
    """x force of the homogeneous continuum-only slab under the bonded plate, gamma = 0.15."""
    cfg = _cfg(flat, homogeneous=True)
    return _plate_shear(flat, cfg, _model(flat, cfg, "no_CSK", with_membrane=False), 0.15).summary["shear_force_pN"]


@pytest.mark.parametrize("wrinkling", [True, False], ids=["wrinkling", "taut"])
def test_membrane_share_of_the_shear_force(flat, continuum_plate_force, wrinkling):
    """With the membrane (no_CSK), the top moved as a rigid plate by gamma t in x (y, z held;
    `top_face: rigid_increment`): the force over the continuum-only slab is the side membranes'
    closed form.

    The bottom membrane is fixed and the top one translates rigidly: they carry nothing.  Each
    side face of length L carries L f_x(theta) (`_side_membrane_force_per_length`); summed over the
    six faces, to first order in gamma,
        taut:      dF = mu_t gamma L sum cos^2 = 3 mu_t gamma L,
        wrinkled:  dF = 3/4 * 3 mu_t gamma L = 9/4 mu_t gamma L
    (mu_t = G_m t_m; the wrinkled membrane carries only the tension diagonal of the shear), and the
    exact homogeneous values at gamma = 0.15 are checked (taut 3.3% above first order, wrinkled
    15%).  The membrane meets the continuum only along the strip about t wide under the side
    faces, where it may restore the continuum's free-edge deficit of test 2 (at most 3 G gamma L t)
    and load it at the corners, so dF is within 3 G gamma L t of the closed form (2.5-3%).
    Measured dF / closed form: 0.9978 (wrinkling), 0.9995 (taut).

    Not under the paper's conditions (`top_face: x_increment`, top y and z free): the side
    membranes' tension then pulls the top edge down (by up to ~0.6 f t) and sideways, and dF
    falls to 42% (wrinkling) / 78% (taut) of the closed form, a coupled edge problem without a
    closed form.
    """
    gamma = 0.15
    cfg = _cfg(flat, homogeneous=True, wrinkling=wrinkling)
    mu_t = cfg["materials"]["membrane"]["shear_modulus_Pa"] * cfg["materials"]["membrane"]["thickness_um"]
    g = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"]
    closed = flat.edge * sum(_side_membrane_force_per_length(mu_t, gamma, th, wrinkling) for th in THETAS)
    small = 1e-4  # the closed forms' small-strain limits
    first_order = (0.75 if wrinkling else 1.0) * 3.0 * mu_t * small * flat.edge
    limit = flat.edge * sum(_side_membrane_force_per_length(mu_t, small, th, wrinkling) for th in THETAS)
    assert limit == pytest.approx(first_order, rel=10 * small)
    model = _model(flat, cfg, "no_CSK")
    out = _plate_shear(flat, cfg, model, gamma)
    top = model.face_nodes("top")
    np.testing.assert_allclose(out.result.state.u_um[top], np.tile([gamma * flat.t, 0.0, 0.0], (top.size, 1)),
                               rtol=0.0, atol=1e-12)  # the plate: no prestress, so from the mesh
    extra = out.summary["shear_force_pN"] - continuum_plate_force
    assert abs(extra - closed) < 3.0 * g * gamma * flat.edge * flat.t


# ---- 4. consistent lumping of the top traction ------------------------------------------------


def test_top_face_weights_are_the_shape_function_integrals():
    """w_a = int_top N_a dA, and a uniform traction of total F gives f_a = F w_a / sum(w).

    Flat triangles of area A_e: tri3 w_a = sum A_e / 3 over its triangles; tri6 corners 0 and
    mid-edge nodes A_e / 3 (exact).  Curved tri6 (six triangles on a sphere of radius R, element
    size h, mid-edge nodes on the sphere): against a 144-point rule of our own; the face's rule
    integrates N_a times the area element, which is not a polynomial on a curved triangle, with an
    error of order (h/R)^2 A_e (measured 1.7e-4 A_e at h/R = 0.1; the corners then get ~1e-4 A_e,
    not 0).  The patch's area is the spherical hexagon's, R^2 times the spherical excess, up to
    (h/R)^4.
    Nodes off the face get no weight and no force.
    """
    rng = np.random.default_rng(7)
    # tri3: an irregular, non-planar fan of flat triangles around a centre node, one spare node
    ang = np.sort(rng.uniform(0, 2 * np.pi, 7))
    rim = np.stack([rng.uniform(1.0, 3.0, 7) * np.cos(ang), rng.uniform(1.0, 3.0, 7) * np.sin(ang),
                    rng.uniform(-0.5, 0.5, 7)], -1)
    x3 = np.vstack([[0.0, 0.0, 0.2], rim, [5.0, 5.0, 5.0]])
    t3 = np.array([[0, 1 + i, 1 + (i + 1) % 7] for i in range(7)])
    area = 0.5 * np.linalg.norm(np.cross(x3[t3[:, 1]] - x3[t3[:, 0]], x3[t3[:, 2]] - x3[t3[:, 0]]), axis=1)
    expected3 = np.bincount(t3.ravel(), weights=np.repeat(area / 3.0, 3), minlength=len(x3))
    np.testing.assert_allclose(face_node_weights_um2(_face(x3, t3)), expected3, rtol=1e-12, atol=1e-14)

    # tri6 with straight edges: corners 0, mid-edge nodes A_e / 3
    x6, t6 = _to_tri6(x3, t3)
    expected6 = np.bincount(t6[:, 3:].ravel(), weights=np.repeat(area / 3.0, 3), minlength=len(x6))
    np.testing.assert_allclose(face_node_weights_um2(_face(x6, t6)), expected6, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(_shape_integrals(x6, t6), expected6, rtol=1e-12, atol=1e-12)  # our own rule

    # curved tri6: a fan on a sphere cap, mid-edge nodes on the sphere
    radius, h = 20.0, 2.0
    polar = h / radius
    phi = np.arange(6) * np.pi / 3
    pole = np.array([[0.0, 0.0, radius]])
    ring = radius * np.stack([np.sin(polar) * np.cos(phi), np.sin(polar) * np.sin(phi), np.full(6, np.cos(polar))], -1)
    on_sphere = lambda p: radius * p / np.linalg.norm(p, axis=1, keepdims=True)  # noqa: E731
    xc, tc = _to_tri6(np.vstack([pole, ring]), np.array([[0, 1 + i, 1 + (i + 1) % 6] for i in range(6)]), on_sphere)
    w_exact = _shape_integrals(xc, tc)
    u = xc / radius  # the six spherical triangles' area R^2 E, E = 2 atan2(|a.(b x c)|, 1 + a.b + b.c + c.a)
    excess = sum(2 * np.arctan2(abs(a @ np.cross(b, c)), 1 + a @ b + b @ c + c @ a) for a, b, c in u[tc[:, :3]])
    assert w_exact.sum() == pytest.approx(radius**2 * excess, rel=polar**4)  # quadratic patch ~ sphere
    w = face_node_weights_um2(_face(xc, tc))
    a_elem = w_exact.sum() / len(tc)
    np.testing.assert_allclose(w, w_exact, rtol=0.0, atol=(h / radius) ** 2 * a_elem)

    # the traction: every face node once, along the axis, adding up to the total, in proportion to w
    for x, tris, weights in ((x3, t3, expected3), (xc, tc, w_exact)):
        total = 123.4
        dofs, forces = top_face_traction_forces(_face(x, tris), total, axis=1)
        nodes = np.unique(tris)
        np.testing.assert_array_equal(dofs, 3 * nodes + 1)
        assert forces.sum() == pytest.approx(total, rel=1e-12)
        np.testing.assert_allclose(forces, total * weights[nodes] / weights.sum(), rtol=0.0,
                                   atol=(h / radius) ** 2 * total / len(tris))


def test_flat_top_face_weights_add_up_to_the_hexagon(flat):
    """On the flat model's (planar) top face the weights are exact: sum = 3 sqrt(3)/2 L^2, each
    w_a = int N_a dA (our own rule), and the traction forces add up to the total."""
    model = _model(flat, flat.cfg, "no_CSK")
    w = face_node_weights_um2(model)
    assert w.sum() == pytest.approx(flat.area, rel=1e-12)
    np.testing.assert_allclose(w, _shape_integrals(model.state0.x0_um, model.face_tris("top"), 4),
                               rtol=0.0, atol=1e-12 * flat.area)
    dofs, forces = top_face_traction_forces(model, 1000.0)
    assert forces.sum() == pytest.approx(1000.0, rel=1e-12) and np.all(dofs % 3 == 0)


# ---- 5. homogeneous simple shear under the consistent top traction ----------------------------


def test_uniform_top_traction_gives_homogeneous_simple_shear(flat):
    """Homogeneous slab (no cytoskeleton, no membrane), bottom fixed, y and z of every node held,
    x free; the top carries a uniform x traction tau as consistent nodal forces
    (`top_face_traction_forces`).

    u_x = gamma z, u_y = u_z = 0 gives F = I + gamma e_x e_z, J = 1, and the neo-Hookean
    P = G J^-2/3 (F - I1/3 F^-T) + K J (J - 1) F^-T = G (F - (1 + gamma^2/3) F^-T): P_xz = G gamma,
    P_xx = -G gamma^2 / 3, P_xy = 0.  With the side faces' x traction P_xx n_x applied as dead
    loads (consistent nodal forces), that state satisfies every x equation exactly, at finite
    strain, with tau = G gamma: every node has u_x = (tau / G) z, the top tau t / G.  The tet10
    reproduce the linear field exactly (isoparametric), and at constant P their nodal forces
    int grad N_a . P dV have the integrand cof(J) grad_xi N_a, cubic on the tets whose mid-edge
    nodes sit on the curved nucleus surface: with a degree-3 rule the discrete equations hold
    exactly, and the solve reproduces the state to the solver's tolerance.  (The default degree-2
    rule misses it there by ~3e-5 of the top displacement: a quadrature error.)
    """
    cfg = _cfg(flat, homogeneous=True)
    g = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"]
    gamma = 0.15
    tau = g * gamma
    model = _model(flat, cfg, "no_CSK", with_membrane=False, quadrature_degree=3)
    x0 = model.state0.x0_um
    nodes = np.arange(model.dofmap.n_nodes)
    bottom = model.face_nodes("bottom")
    held = [Dirichlet(3 * bottom, 0.0), Dirichlet(3 * nodes + 1, 0.0), Dirichlet(3 * nodes + 2, 0.0)]
    top_dofs, top_forces = top_face_traction_forces(model, tau * flat.area, axis=0)
    side = model.face_tris("side")
    normal = np.cross(x0[side[:, 1]] - x0[side[:, 0]], x0[side[:, 2]] - x0[side[:, 0]])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    normal *= np.sign(np.einsum("ei,ei->e", normal[:, :2], x0[side].mean(axis=1)[:, :2]))[:, None]  # outward
    side_fx = np.zeros(len(x0))
    for e in range(len(side)):  # the plane triangle's N_a integrals times P_xx n_x
        side_fx += _shape_integrals(x0, side[e:e + 1], 4) * (-g * gamma**2 / 3.0) * normal[e, 0]
    side_nodes = np.unique(side)
    loads = [NodalForce(top_dofs, top_forces), NodalForce(3 * side_nodes, side_fx[side_nodes])]
    res = solve(model.element_sets, model.dofmap, model.state0,
                [LoadStep("traction", dirichlet=held, forces=loads, n_increments=3)], _options(cfg, model))
    u = res.state.u_um
    top = model.face_nodes("top")
    assert u[top, 0].mean() == pytest.approx(tau * flat.t / g, rel=1e-6)
    np.testing.assert_allclose(u[:, 0], gamma * x0[:, 2], rtol=0.0, atol=1e-6 * gamma * flat.t)
