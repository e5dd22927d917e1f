"""Frictionless rigid-plate contact: Hertz, releases, the contact options, contact changes
inside Newton, the stabilisation.

Small problems are a linear substructure (a fixed stiffness matrix on the z DOFs of a few
nodes, x and y held), so that every active-set pass is one linear solve and every expected
number is a closed form: with active set A (z prescribed to the plate) the free nodes F sit
at u_F = -K_FF^-1 K_FA u_A and the plate's reactions are r = K u.  The continuum problems are
a ball meshed directly with gmsh (an eighth of it on the three symmetry planes).

Sign convention (endopipe.fem.contact): the reaction r = f_int - f_ext at a contact DOF is the
force the plate exerts on the body; a plate with `side` s pushes when s r > 0 and pulls when
s r < 0.
Units: um, pN, Pa.
"""
import numpy as np
import pytest

from endopipe.fem.elements.solid import SolidElementSet
from endopipe.fem.contact import PlaneContacts, RigidPlane, plane_force, plane_pulling_force_pN
from endopipe.fem.materials import NeoHookean
from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions
from endopipe.fem.state import DofMap, State

from conftest import COARSE, REPO

GMSH_TO_VTK_TET10 = np.array([0, 1, 2, 3, 4, 5, 6, 7, 9, 8])


# ---- helpers ----------------------------------------------------------------------------------


class LinearSubstructure:
    """One 'element' with a constant symmetric stiffness K on the given DOFs: f = K u."""

    name = "substructure"

    def __init__(self, dofs, K):
        self.dofs = np.asarray(dofs, dtype=np.int64)[None, :]
        self.K = np.asarray(K, dtype=float)

    def evaluate(self, state, load):
        u = state.u_um.reshape(-1)[self.dofs[0]]
        return (self.K @ u)[None], self.K[None]

    def admissible(self, state):
        return True


def z_nodes(z0, K):
    """Nodes at (0, 0, z0[i]) coupled in z by K; their x and y held by a Dirichlet set."""
    n = len(z0)
    x0 = np.column_stack([np.zeros(n), np.zeros(n), np.asarray(z0, float)])
    held = Dirichlet(np.concatenate([3 * np.arange(n), 3 * np.arange(n) + 1]), 0.0)
    return [LinearSubstructure(3 * np.arange(n) + 2, K)], DofMap(n, []), State.initial(x0, 0), held


def with_active_set(K, z0, plate_z, active):
    """Closed form for a given active set: z of every node and the z reactions (linear algebra)."""
    K = np.asarray(K, float)
    n = len(z0)
    a = np.asarray(sorted(active), dtype=np.int64)
    f = np.setdiff1d(np.arange(n), a)
    u = np.zeros(n)
    u[a] = plate_z - np.asarray(z0, float)[a]
    if f.size:
        u[f] = -np.linalg.solve(K[np.ix_(f, f)], K[np.ix_(f, a)] @ u[a])
    return np.asarray(z0, float) + u, K @ u


def release_threshold(result, opt):
    """The pulling force below which contact.py releases a frictionless node (its `scale`)."""
    return opt.atol_pN + 1e-9 * np.abs(result.residual).max()


def pushes(result, plane, nodes):
    """side * reaction of `nodes` along the plate normal (> 0: pushing)."""
    return plane.side * result.residual[3 * np.asarray(nodes, dtype=np.int64) + plane.axis]


def eighth_ball(radius, h_fine, h_coarse, r_fine, order):
    """Ball x, y, z >= 0 of `radius` (gmsh OCC), element size h_fine within r_fine of the pole
    (0, 0, R), growing by 0.5 per unit distance to h_coarse; order 2: curved tet10 (VTK order)."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        opt = gmsh.option.setNumber
        for name, value in (("General.Terminal", 0), ("General.NumThreads", 1), ("Mesh.RandomSeed", 0),
                            ("Mesh.Algorithm", 6), ("Mesh.Algorithm3D", 1), ("Mesh.Optimize", 1),
                            ("Mesh.SecondOrderLinear", 0), ("Mesh.MeshSizeFromPoints", 0),
                            ("Mesh.MeshSizeFromCurvature", 0), ("Mesh.MeshSizeExtendFromBoundary", 0),
                            ("Mesh.MeshSizeMax", h_coarse)):
            opt(name, value)
        gmsh.model.add("eighth_ball")
        occ = gmsh.model.occ
        occ.intersect([(3, occ.addSphere(0, 0, 0, radius))], [(3, occ.addBox(0, 0, 0, 2 * radius, 2 * radius, 2 * radius))])
        occ.synchronize()
        field = gmsh.model.mesh.field
        field.add("MathEval", 1)
        dist = f"Sqrt(x*x + y*y + (z - {radius})*(z - {radius}))"
        field.setString(1, "F", f"Min({h_coarse}, {h_fine} + 0.5 * Max(0, {dist} - {r_fine}))")
        field.setAsBackgroundMesh(1)
        gmsh.model.mesh.generate(3)
        if order == 2:
            gmsh.model.mesh.setOrder(2)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, enodes = gmsh.model.mesh.getElementsByType(11 if order == 2 else 4)
    finally:
        gmsh.finalize()
    xyz = np.asarray(xyz).reshape(-1, 3)
    row = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    row[np.asarray(tags, dtype=np.int64)] = np.arange(len(tags))
    conn = row[np.asarray(enodes, dtype=np.int64).reshape(-1, 10 if order == 2 else 4)]
    if order == 2:
        conn = conn[:, GMSH_TO_VTK_TET10]
    used = np.unique(conn)
    new = np.full(len(xyz), -1, dtype=np.int64)
    new[used] = np.arange(used.size)
    return xyz[used], new[conn]


def ball_problem(radius, G, K, h_fine, h_coarse, r_fine, order):
    """Eighth ball on the symmetry planes x = 0, y = 0, z = 0; candidates: its spherical surface."""
    x, conn = eighth_ball(radius, h_fine, h_coarse, r_fine, order)
    dm = DofMap(len(x), [])
    es = SolidElementSet("ball", conn, x, dm.solid_element_dofs(conn), G, K)
    sym = Dirichlet(np.concatenate([3 * np.flatnonzero(np.abs(x[:, a]) < 1e-9 * radius) + a for a in range(3)]), 0.0)
    surface = np.flatnonzero(np.abs(np.linalg.norm(x, axis=1) - radius) < 1e-6 * radius)
    return es, dm, State.initial(x, 0), sym, surface


# ---- 1. Hertz -----------------------------------------------------------------------------------


def test_hertz_sphere_between_frictionless_plates():
    """Ball of radius R = 5 um (neo-Hookean G = 170 Pa, K = 2 G / 3: small-strain E = 2 G = 340 Pa,
    nu = 0) squeezed between two frictionless rigid plates, each moving in by d (plate travel
    2 d in total), modelled as an eighth on the symmetry planes with the top plate only.

    Hertz (Johnson, Contact Mechanics, 1985, eqs. 4.22-4.23; Timoshenko & Goodier sec. 140)
    for each sphere-plate contact: F = (4/3) E* sqrt(R_eff) d^(3/2), E* = E / (1 - nu^2)
    against a rigid plate, R_eff = R, contact radius a = sqrt(R d).  The eighth carries F / 4.

    Mesh: curved tet10 (gmsh, order 2), size 0.1 um within 0.3 um of the pole, growing to 1 um;
    a / h = 5 and 7 at d / R = 0.01 and 0.02 (1% and 2% of the diameter), 1542 nodes.
    Measured: F / F_Hertz = 1.012 and 1.021 (a finer mesh, 0.06 um: 1.006 and 1.019), the
    exponent d log F / d log d between the two = 1.513.  The deviation grows like a / R (finite
    size of the sphere and finite strain, both neglected by Hertz) and with nu: the same mesh
    with nu = 0.3 gives 1.052 and 1.071, so nu = 0 is the cleanest check of the contact itself.
    """
    R, G = 5.0, 170.0
    K = 2.0 * G / 3.0
    es, dm, st, sym, surface = ball_problem(R, G, K, h_fine=0.1, h_coarse=1.0, r_fine=0.3, order=2)
    mat = NeoHookean(G, K)
    e_star = mat.youngs_modulus_Pa / (1.0 - mat.poisson_ratio**2)
    approaches = [0.01 * R, 0.02 * R]
    steps, start = [], R
    for i, d in enumerate(approaches):
        steps.append(LoadStep(f"press{i}", dirichlet=[sym], contacts=[RigidPlane("top", surface, 2, -1, start, R - d)],
                              n_increments=2))
        start = R - d
    forces = []

    def record(rec, state, result):
        if rec["load_fraction"] == 1.0:
            plate = steps[rec["step_index"]].contacts[0]
            nodes = np.array(sorted(result.contact_active["top"]))
            # active nodes lie on the plate and every one pushes
            np.testing.assert_allclose(state.x_um[nodes, 2], plate.end_um, rtol=0, atol=1e-12)
            forces.append((4.0 * -plane_force(result, plate)[2], nodes.size))

    solve([es], dm, st, steps, SolverOptions(linear_solver="pardiso"), on_increment=record)
    assert len(forces) == 2
    for d, (force, n_active) in zip(approaches, forces):
        hertz = 4.0 / 3.0 * e_star * np.sqrt(R) * d**1.5
        print(f"d/R = {d / R:.3f}: F = {force:.4f} pN, Hertz {hertz:.4f} pN, ratio {force / hertz:.4f}, {n_active} active nodes")
        assert n_active >= 30  # the patch spans several elements
        assert force == pytest.approx(hertz, rel=0.03)
    exponent = np.log(forces[1][0] / forces[0][0]) / np.log(approaches[1] / approaches[0])
    assert exponent == pytest.approx(1.5, abs=0.03)


# ---- 2. releases --------------------------------------------------------------------------------

# Nodes B (z = 1) and C (z = 0.95) on ground springs k_B = 2, k_C = 1, coupled by k_BC = 4.
# The plate comes down from z = 1.2 to 0.8 in one increment.  Pass 1 (nothing active) ends at
# u = 0 with both nodes through the plate; with both on the plate C is pulled:
# r_C = -k_BC (-0.2) + (k_C + k_BC)(-0.15) = +0.05 pN (side -1: pulling), r_B = -0.6 pN.
# Released, C hangs at u_C = k_BC u_B / (k_C + k_BC) = -0.16 (z = 0.79, off the plate) and
# r_B = (k_B + k_BC)(-0.2) - k_BC (-0.16) = -0.56 pN.
SPRINGS_K = np.array([[2.0 + 4.0, -4.0], [-4.0, 1.0 + 4.0]])
SPRINGS_Z0 = [1.0, 0.95]


def test_no_release_keeps_a_node_activated_in_the_same_increment():
    """contact_releases_per_increment = 0: PlaneContacts.settle promises that a
    node activated in an increment is not released in it (it may pull: a small adhesive
    force), and that the next increment starts from a clean slate (then it is released)."""
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    press = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8)
    hold = RigidPlane("plate", [0, 1], 2, -1, 0.8, 0.8)
    opt = SolverOptions(linear_solver="superlu", contact_releases_per_increment=0, contact_update="passes")
    seen = []
    solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[press], n_increments=1),
                         LoadStep("hold", dirichlet=[held], contacts=[hold], n_increments=1)], opt,
          on_increment=lambda rec, s, r: seen.append((set(r.contact_active["plate"]), s.x_um[:, 2].copy(),
                                                      r.residual[[2, 5]].copy())))
    (act1, z1, r1), (act2, z2, r2) = seen
    z_both, r_both = with_active_set(SPRINGS_K, SPRINGS_Z0, 0.8, {0, 1})
    assert act1 == {0, 1}
    np.testing.assert_allclose(z1, z_both, atol=1e-12)
    np.testing.assert_allclose(r1, r_both, atol=1e-9)
    assert r1[1] == pytest.approx(0.05, abs=1e-9) and r1[0] == pytest.approx(-0.6, abs=1e-9)  # C pulls, B pushes
    z_b, r_b = with_active_set(SPRINGS_K, SPRINGS_Z0, 0.8, {0})
    assert act2 == {0}  # the next increment releases C
    np.testing.assert_allclose(z2, z_b, atol=1e-12)
    assert z2[1] == pytest.approx(0.79, abs=1e-12) and r2[0] == pytest.approx(-0.56, abs=1e-9)


def test_held_plate_keeps_every_node_it_reached_and_may_pull():
    """mode "held" (the paper's prescribed flattening, Section 2.2.1): the two springs as above;
    in the next increment the frictionless plate releases C, the held plate keeps it on the
    plate and pulls on it (closed form with the active set {B, C} at the same plate height)."""
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    press = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8, "held")
    hold = RigidPlane("plate", [0, 1], 2, -1, 0.8, 0.8, "held")
    seen = []
    solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[press], n_increments=1),
                         LoadStep("hold", dirichlet=[held], contacts=[hold], n_increments=1)],
          SolverOptions(linear_solver="superlu", contact_releases_per_increment=1),
          on_increment=lambda rec, s, r: seen.append((set(r.contact_active["plate"]), s.x_um[:, 2].copy(),
                                                      r.residual[[2, 5]].copy())))
    z_both, r_both = with_active_set(SPRINGS_K, SPRINGS_Z0, 0.8, {0, 1})
    for act, z, r in seen:
        assert act == {0, 1}
        np.testing.assert_allclose(z, z_both, atol=1e-12)
        np.testing.assert_allclose(r, r_both, atol=1e-9)
        assert r[1] == pytest.approx(0.05, abs=1e-9)  # the plate pulls on C (side -1: r > 0 pulls)
    with pytest.raises(ValueError, match="frictionless, held, bonded"):
        RigidPlane("plate", [0], 2, -1, 1.0, 0.5, "sticky")


def test_one_release_leaves_no_pulling_node():
    """contact_releases_per_increment = 1 on the two springs: C is released in the increment
    that activated it (closed form above), after three passes (contact_update "passes"; the
    same inside one pass with "in_newton": test_in_newton_releases_without_a_new_pass...)."""
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    plate = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8)
    opt = SolverOptions(linear_solver="superlu", contact_releases_per_increment=1, contact_update="passes")
    res = solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)], opt)
    assert set(res.contact_active["plate"]) == {0}
    assert res.state.x_um[1, 2] == pytest.approx(0.79, abs=1e-12)
    assert res.residual[2] == pytest.approx(-0.56, abs=1e-9) and plane_force(res, plate)[2] == pytest.approx(-0.56, abs=1e-9)
    assert res.increments[-1]["active_set_passes"] == 3  # none, {B, C}, {B}


def test_released_ball_never_pulls_on_the_plate_while_loaded_and_unloaded():
    """Eighth ball (R = 5 um, G = 170 Pa, K = 368.3 Pa: nu = 0.3; linear tets, 130 nodes) pressed
    by d = 0.2 um and partly unloaded to d = 0.05 um; with one release per increment, at the end
    of every increment every active node lies on the plate and pushes (side r >= -the release
    threshold), and the patch shrinks on unloading (nodes are released)."""
    R = 5.0
    es, dm, st, sym, surface = ball_problem(R, 170.0, 368.3, h_fine=0.25, h_coarse=1.5, r_fine=0.5, order=1)
    down = RigidPlane("top", surface, 2, -1, R, R - 0.2)
    up = RigidPlane("top", surface, 2, -1, R - 0.2, R - 0.05)
    opt = SolverOptions(linear_solver="pardiso", contact_releases_per_increment=1)
    seen = []

    def check(rec, state, result):
        plate = down if rec["step"] == "down" else up
        nodes = np.array(sorted(result.contact_active["top"]))
        np.testing.assert_allclose(state.x_um[nodes, 2], plate.position(rec["load_fraction"]), rtol=0, atol=1e-12)
        push = pushes(result, plate, nodes)
        seen.append((rec["step"], nodes.size, push.min()))
        assert push.min() >= -release_threshold(result, opt), (rec["step"], rec["load_fraction"], push.min())

    solve([es], dm, st, [LoadStep("down", dirichlet=[sym], contacts=[down], n_increments=3),
                         LoadStep("up", dirichlet=[sym], contacts=[up], n_increments=3)], opt, on_increment=check)
    loaded = max(n for step, n, _ in seen if step == "down")
    assert seen[-1][0] == "up" and 0 < seen[-1][1] < loaded


# ---- 3. options ---------------------------------------------------------------------------------


def test_loose_active_set_passes_end_at_the_strict_tolerance():
    """contact_pass_rtol = 1e-2 (passes that still revise the active set converge loosely) on the
    released ball: the final state of every increment meets the strict residual criterion
    |R_free| <= rtol F_ref + atol (F_ref = max(|R_constrained| + |f_ext|, |f_int|_abs), newton.py),
    equals the strict-pass result to the solver tolerance, and costs fewer Newton iterations."""
    R = 5.0
    es, dm, st, sym, surface = ball_problem(R, 170.0, 368.3, h_fine=0.25, h_coarse=1.5, r_fine=0.5, order=1)
    plate = RigidPlane("top", surface, 2, -1, R, R - 0.2)
    step = LoadStep("down", dirichlet=[sym], contacts=[plate], n_increments=3)
    results = {}
    for rtol_pass in (1e-6, 1e-2):
        opt = SolverOptions(linear_solver="pardiso", contact_releases_per_increment=1, contact_pass_rtol=rtol_pass)
        final_residuals = []

        def check(rec, state, result, opt=opt, final_residuals=final_residuals):
            nodes = np.array(sorted(result.contact_active["top"]), dtype=np.int64)
            constrained = np.zeros(dm.n_dofs, dtype=bool)
            constrained[sym.dofs] = True
            constrained[3 * nodes + 2] = True
            r = result.residual
            fe, _ = es.evaluate(state, {})
            f_abs = np.zeros(dm.n_dofs)
            np.add.at(f_abs, es.dofs, np.abs(fe))
            f_ref = max(np.linalg.norm(r[constrained]) + np.linalg.norm(result.f_ext), np.linalg.norm(f_abs))
            final_residuals.append(np.linalg.norm(r[~constrained]) / (opt.rtol * f_ref + opt.atol_pN))

        res = solve([es], dm, st, [step], opt, on_increment=check)
        results[rtol_pass] = (res, final_residuals)
    (strict, strict_ratio), (loose, loose_ratio) = results[1e-6], results[1e-2]
    assert max(strict_ratio) <= 1.0 and max(loose_ratio) <= 1.0
    assert any(rec["active_set_passes"] > 1 for rec in loose.increments)
    assert set(loose.contact_active["top"]) == set(strict.contact_active["top"])
    scale = np.abs(strict.state.u_um).max()
    np.testing.assert_allclose(loose.state.u_um, strict.state.u_um, rtol=0, atol=1e-5 * scale)
    assert plane_force(loose, plate)[2] == pytest.approx(plane_force(strict, plate)[2], rel=1e-5)
    assert sum(r["iterations"] for r in loose.increments) < sum(r["iterations"] for r in strict.increments)


def test_contact_tol_um_sets_the_penetration_that_activates_a_node():
    """One node on a ground spring k = 2 at z = 1; the plate comes down to z = 1 - 0.005.  A node
    joins the active set when it penetrates by more than contact_tol_um: with the default 1e-9
    it is pushed down, force k 0.005 = 0.01 pN; with 0.01 um it is left 0.005 um inside the
    plate with no force.  A bonded plate within contact_tol_um of a node where the step starts
    ties the node from the first solve (PlaneContacts.start_step, `touching`): lifted by 0.1 um,
    the node follows and the plate pulls k 0.1 = 0.2 pN; beyond the tolerance nothing is tied."""
    k, pen = 2.0, 0.005
    K = np.array([[k]])
    for tol, active, z, r in ((1e-9, {0}, 1.0 - pen, -k * pen), (0.01, set(), 1.0, 0.0)):
        sets, dm, st, held = z_nodes([1.0], K)
        plate = RigidPlane("plate", [0], 2, -1, 1.2, 1.0 - pen)
        res = solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=2)],
                    SolverOptions(linear_solver="superlu", contact_tol_um=tol))
        assert set(res.contact_active["plate"]) == active, tol
        assert res.state.x_um[0, 2] == pytest.approx(z, abs=1e-12)
        assert res.residual[2] == pytest.approx(r, abs=1e-9)
    gap = 0.003
    for tol, tied in ((0.01, True), (1e-3, False)):
        sets, dm, st, held = z_nodes([1.0], K)
        pipette = RigidPlane("pip", [0], 2, -1, 1.0 + gap, 1.1, "bonded")
        res = solve(sets, dm, st, [LoadStep("lift", dirichlet=[held], contacts=[pipette], n_increments=2)],
                    SolverOptions(linear_solver="superlu", contact_tol_um=tol))
        assert (0 in res.contact_active["pip"]) == tied, tol
        assert res.state.x_um[0, 2] == pytest.approx(1.1 if tied else 1.0, abs=1e-12)
        assert res.residual[2] == pytest.approx(k * 0.1 if tied else 0.0, abs=1e-9)


# Three nodes coupled by an SPD stiffness (a linear substructure), plate from z = 1.5 to 0.7 in
# one increment, one release allowed.  Pass 2 (all three on the plate): nodes 0 and 2 pull and
# are released together; with node 1 alone on the plate node 0 then sits 0.0375 um inside it:
# z = 0.7375 (K_FF u_F = -K_FA u_A, F = {0, 2}).
LEVER_K = np.array([[13.0, -6.0, 2.0], [-6.0, 18.0, -7.0], [2.0, -7.0, 4.0]])
LEVER_Z0 = [0.8, 1.0, 0.9]


def _lever(reactivation_um):
    sets, dm, st, held = z_nodes(LEVER_Z0, LEVER_K)
    plate = RigidPlane("plate", [0, 1, 2], 2, -1, 1.5, 0.7)
    opt = SolverOptions(linear_solver="superlu", contact_releases_per_increment=1, contact_reactivation_um=reactivation_um)
    return solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)], opt), plate


def test_released_node_within_the_reactivation_depth_stays_released():
    """contact_reactivation_um = 0.1 > 0.0375: node 0, released in this increment, is not put back
    (anti-cycling, PlaneContacts._activate_penetrating): it is left 0.0375 um inside the plate."""
    z_all, r_all = with_active_set(LEVER_K, LEVER_Z0, 0.7, {0, 1, 2})
    assert r_all[0] > 0 and r_all[2] > 0 and r_all[1] < 0  # side -1: nodes 0 and 2 pull
    z1, r1 = with_active_set(LEVER_K, LEVER_Z0, 0.7, {1})
    assert z1[0] - 0.7 == pytest.approx(0.0375, abs=1e-12)
    res, plate = _lever(0.1)
    assert set(res.contact_active["plate"]) == {1}
    np.testing.assert_allclose(res.state.x_um[:, 2], z1, atol=1e-12)
    np.testing.assert_allclose(res.residual[2::3], r1, atol=1e-9)


def test_released_node_beyond_the_reactivation_depth_is_put_back_on_the_plate():
    """contact_reactivation_um = 1e-3 < 0.0375: node 0 is re-activated, so nodes 0 and 1 lie on
    the plate (z = 0.7) and node 0 pushes: r = K u with active set {0, 1}, r_0 = -0.45 pN.

    This failed before Newton refused to converge with a prescribed move still pending: the
    node was re-activated inside Newton when the free residual was already tiny, and the pass
    was accepted with the node active but 0.0375 um inside the plate."""
    z01, r01 = with_active_set(LEVER_K, LEVER_Z0, 0.7, {0, 1})
    assert r01[0] == pytest.approx(-0.45, abs=1e-12)
    res, plate = _lever(1e-3)
    assert set(res.contact_active["plate"]) == {0, 1}
    np.testing.assert_allclose(res.state.x_um[:, 2], z01, atol=1e-12)
    np.testing.assert_allclose(res.residual[2::3], r01, atol=1e-9)


# ---- 4. contact changes inside Newton (SolverOptions.contact_update = "in_newton") ---------------


def _springs(update, releases, **options):
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    plate = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8)
    opt = SolverOptions(linear_solver="superlu", contact_releases_per_increment=releases, contact_update=update,
                        **options)
    return solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)], opt), plate


def test_in_newton_releases_without_a_new_pass_and_keeps_the_anti_cycling_rule():
    """The two springs (closed forms above) with contact_update "in_newton": the linear problem
    converges in every iterate, so the set changes inside Newton (activate B and C, then release
    C) in one pass.  One release allowed: C is released (z_C = 0.79, r_B = -0.56 pN), as with
    passes (3 passes there).  No release allowed: C is kept and pulls 0.05 pN, as
    with passes: the in-Newton update obeys contact_releases_per_increment."""
    res, plate = _springs("in_newton", 1)
    rec = res.increments[-1]
    assert set(res.contact_active["plate"]) == {0}
    assert res.state.x_um[1, 2] == pytest.approx(0.79, abs=1e-12)
    assert res.residual[2] == pytest.approx(-0.56, abs=1e-9)
    assert plane_pulling_force_pN(res, plate) == 0.0
    assert rec["active_set_passes"] == 1 and rec["contact_updates_in_newton"] == 2  # {B, C}, then {B}
    kept, _ = _springs("in_newton", 0)
    assert set(kept.contact_active["plate"]) == {0, 1}
    assert kept.residual[5] == pytest.approx(0.05, abs=1e-9)  # side -1: C pulls
    assert kept.increments[-1]["contact_updates_in_newton"] == 1  # the activation only
    with pytest.raises(ValueError, match="contact_update must be one of passes, in_newton"):
        SolverOptions(contact_update="semi_smooth")


def test_a_release_inside_newton_is_undone_when_the_node_comes_back():
    """PlaneContacts.update (contact_update "in_newton") releases tentatively.  One node, active
    since an earlier increment, under a fixed plate at z = 1 (side -1); the reaction r_z = +1 pN
    pulls.  Released by `update` at an unconverged iterate, then pushed 0.01 um through the
    plate (beyond contact_reactivation_um = 1e-4) by the next iterate, it is re-activated as if
    never released: at the converged pass (`settle`) it pulls and is released, under the
    strict rule (contact_releases_per_increment 0: no release of a node activated in the
    increment).  The same node released by `settle` (a converged pass), or by `update` and held
    through a converged pass, and then pushed back is a node activated in the increment: it
    stays, as with passes."""
    plane = RigidPlane("plate", [0], 2, -1, 1.0, 1.0)
    at_plate = State.initial(np.array([[0.0, 0.0, 1.0]]), 0)
    through = at_plate.updated(np.array([0.0, 0.0, 0.01]))
    pulling = np.array([0.0, 0.0, 1.0])
    opt = SolverOptions(contact_releases_per_increment=0)

    def contacts():
        active = {"plate": {0: None}}
        pc = PlaneContacts([plane], active, {}, opt)
        pc.start_increment()
        return pc, active["plate"]

    pc, active = contacts()
    assert pc.update(0.5, at_plate, pulling) and 0 not in active
    assert pc.activate(0.5, through) and 0 in active
    assert pc.settle(0.5, through, pulling) and 0 not in active
    pc, active = contacts()
    assert pc.settle(0.5, at_plate, pulling) and 0 not in active
    assert pc.activate(0.5, through) and 0 in active
    assert not pc.settle(0.5, through, pulling) and 0 in active
    pc, active = contacts()
    assert pc.update(0.5, at_plate, pulling) and 0 not in active
    assert not pc.settle(0.5, at_plate, pulling)  # the converged pass confirms the release
    assert pc.activate(0.5, through) and 0 in active
    assert not pc.settle(0.5, through, pulling) and 0 in active


def test_the_config_key_reaches_the_solver_options():
    """solver.contact_update (config) -> SolverOptions.contact_update, default in_newton, the
    library's default too; likewise one release per increment and the single-precision solver."""
    from endopipe.config import load_config
    from endopipe.job.run import solver_options

    cfg = load_config(REPO / "config" / "ci.yaml")
    assert cfg["solver"]["contact_update"] == "in_newton" == SolverOptions().contact_update
    opt = solver_options(cfg, lambda msg: None)
    assert opt.contact_update == "in_newton"
    assert opt.contact_releases_per_increment == 1 == SolverOptions().contact_releases_per_increment
    assert opt.linear_solver == "pardiso-single" == SolverOptions().linear_solver
    cfg["solver"]["contact_update"] = "passes"
    assert solver_options(cfg, lambda msg: None).contact_update == "passes"
    assert cfg["solver"]["contact_update_on_cycle"] == "cap" == SolverOptions().contact_update_on_cycle
    cfg["solver"]["contact_update_on_cycle"] = "passes"
    assert solver_options(cfg, lambda msg: None).contact_update_on_cycle == "passes"
    for key, changed in (("contact_update_rtol", 1e-2), ("contact_update_max_in_newton", 3),
                         ("contact_status_rounds", 0)):
        assert cfg["solver"][key] == getattr(SolverOptions(), key), key
        cfg["solver"][key] = changed
        assert getattr(solver_options(cfg, lambda msg: None), key) == changed, key


def test_in_newton_with_no_changes_left_is_the_passes_solver():
    """contact_update_max_in_newton = 0: no change inside Newton is allowed, so "in_newton" runs
    exactly the passes of "passes" (the fallback after too many changes): same records, same
    state; with one change allowed the increment ends with passes, on the same answer."""
    passes, _ = _springs("passes", 1)
    none_left, _ = _springs("in_newton", 1, contact_update_max_in_newton=0)
    for key in ("iterations", "active_set_passes", "residual_history_pN", "contact_updates_in_newton"):
        assert none_left.increments[-1][key] == passes.increments[-1][key], key
    np.testing.assert_array_equal(none_left.state.u_um, passes.state.u_um)
    one_left, _ = _springs("in_newton", 1, contact_update_max_in_newton=1)
    assert one_left.increments[-1]["contact_updates_in_newton"] == 1
    assert one_left.increments[-1]["active_set_passes"] == 2  # then a pass for the release of C
    assert set(one_left.contact_active["plate"]) == {0}
    np.testing.assert_allclose(one_left.state.u_um, passes.state.u_um, rtol=0, atol=1e-12)


def test_in_newton_gives_the_passes_answer_on_the_ball_pressed_and_unloaded():
    """The eighth ball of the release test (linear tets, 130 nodes) pressed by 0.2 um and
    unloaded to 0.05 um, one release per increment, with contact_update "passes" and
    "in_newton": the same increments, at the end of every one the same active set and plate
    force (to the solver tolerance, rtol 1e-6) and no node pulling on the frictionless plate
    (plane_pulling_force_pN within the release threshold); "in_newton" changes the set inside
    Newton and needs a single pass per increment.
    Measured: 42 Newton iterations in 13 passes against 35 in 6 passes with 7 changes inside
    Newton; the forces agree to 1e-13 pN."""
    R = 5.0
    es, dm, st, sym, surface = ball_problem(R, 170.0, 368.3, h_fine=0.25, h_coarse=1.5, r_fine=0.5, order=1)
    down = RigidPlane("top", surface, 2, -1, R, R - 0.2)
    up = RigidPlane("top", surface, 2, -1, R - 0.2, R - 0.05)
    runs = {}
    for update in ("passes", "in_newton"):
        opt = SolverOptions(linear_solver="pardiso", contact_releases_per_increment=1, contact_update=update)
        rows = []

        def record(rec, state, result, opt=opt, rows=rows):
            plate = down if rec["step"] == "down" else up
            rows.append({"step": rec["step"], "load_fraction": rec["load_fraction"],
                         "active": set(result.contact_active["top"]), "force_pN": plane_force(result, plate)[2],
                         "pulling_pN": plane_pulling_force_pN(result, plate),
                         "threshold_pN": release_threshold(result, opt), "passes": rec["active_set_passes"],
                         "in_newton": rec["contact_updates_in_newton"], "iterations": rec["iterations"]})

        solve([es], dm, st, [LoadStep("down", dirichlet=[sym], contacts=[down], n_increments=3),
                             LoadStep("up", dirichlet=[sym], contacts=[up], n_increments=3)], opt, on_increment=record)
        runs[update] = rows
        print(update, sum(r["iterations"] for r in rows), "iterations,", sum(r["passes"] for r in rows), "passes,",
              sum(r["in_newton"] for r in rows), "changes inside Newton")
    passes, in_newton = runs["passes"], runs["in_newton"]
    assert [(r["step"], r["load_fraction"]) for r in in_newton] == [(r["step"], r["load_fraction"]) for r in passes]
    for a, b in zip(passes, in_newton):
        assert b["active"] == a["active"], (b["step"], b["load_fraction"])
        assert b["force_pN"] == pytest.approx(a["force_pN"], rel=1e-6)
        assert b["pulling_pN"] <= len(b["active"]) * b["threshold_pN"]
        assert b["passes"] == 1
    assert sum(r["in_newton"] for r in in_newton) > 0
    assert sum(r["in_newton"] for r in passes) == 0


def _snapping_pair(rule):
    """Two nodes at z = 1 coupled by K = [[1, -2], [-2, 1]] (indefinite: a structure past its
    limit point), pressed by a frictionless plate from z = 1 to 0.9 in one increment.  No
    contact set is consistent: on the plate both pull (r = K u = (0.1, 0.1) pN), released both
    spring back through it (u = 0), one released is pushed to z = 0.8 by the other.  Inside
    Newton the set cycles: release both, both come back through the plate, are re-activated
    and pull again."""
    sets, dm, st, held = z_nodes([1.0, 1.0], [[1.0, -2.0], [-2.0, 1.0]])
    plate = RigidPlane("plate", [0, 1], 2, -1, 1.0, 0.9)
    opt = SolverOptions(linear_solver="superlu", contact_update="in_newton", contact_update_on_cycle=rule)
    return solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)], opt), plate


def test_a_cycling_contact_set_goes_on_with_passes_at_its_first_repeat():
    """contact_update_on_cycle "passes": the snapping pair's set {0, 1} is left once inside
    Newton; when Newton meets it again, it is not left again and the increment goes on with
    passes, where "cap" goes round the cycle until the 10 changes are used up (23 against 5
    iterations here).  Both end where the anti-cycling rule of the passes puts them: on the
    plate, pulling 0.1 pN each, the same state to the last bit.  On the two springs, whose set
    never repeats, the rule changes nothing."""
    cap, plate = _snapping_pair("cap")
    stop, _ = _snapping_pair("passes")
    assert cap.increments[-1]["contact_updates_in_newton"] == SolverOptions().contact_update_max_in_newton == 10
    assert stop.increments[-1]["contact_updates_in_newton"] == 1
    assert stop.increments[-1]["iterations"] < cap.increments[-1]["iterations"] / 3
    for res in (cap, stop):
        assert set(res.contact_active["plate"]) == {0, 1}
        np.testing.assert_allclose(res.residual[[2, 5]], [0.1, 0.1], rtol=1e-12)
        assert plane_pulling_force_pN(res, plate) == pytest.approx(0.2, rel=1e-12)
    np.testing.assert_array_equal(stop.state.u_um, cap.state.u_um)
    springs_cap, _ = _springs("in_newton", 1, contact_update_on_cycle="cap")
    springs_stop, _ = _springs("in_newton", 1, contact_update_on_cycle="passes")
    for key in ("iterations", "active_set_passes", "residual_history_pN", "contact_updates_in_newton"):
        assert springs_stop.increments[-1][key] == springs_cap.increments[-1][key], key
    with pytest.raises(ValueError, match="contact_update_on_cycle must be one of passes, cap"):
        SolverOptions(contact_update_on_cycle="stop")


# ---- 5. penalty contact (SolverOptions.contact = "penalty") ---------------------------------------


SPRINGS_MEAN_DIAGONAL = 5.5  # (k_B + k_BC + k_C + k_BC) / 2: the penalty k is contact_penalty_factor x this


def _pressed_springs(**options):
    """The two springs pressed by the frictionless plate from z = 1.2 to 0.8 in one increment."""
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    plate = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8)
    opt = SolverOptions(linear_solver="superlu", **{"contact": "penalty", **options})
    return solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)], opt), plate


def test_penalty_plate_gives_the_closed_form_of_its_springs():
    """Penalty k on the two springs (K u + k (z_B - 0.8) e_B = 0 once C has left the plate):
    u_C = k_BC u_B / (k_C + k_BC) = 0.8 u_B and (k_B + k_BC + k - 0.8 k_BC) u_B = -0.2 k, so
    u_B = -0.2 k / (2.8 + k), the plate force -k (0.2 + u_B) = -0.56 k / (2.8 + k) (-> -0.56 pN,
    the active set's, as k grows) and B's penetration 0.56 / (2.8 + k) um.  The force law is
    piecewise linear, so Newton ends in finitely many iterations: two (both nodes in the first
    tangent, B alone in the second), the line search never failing, so that the direction is
    never solved again for its contact status (contact_status_rounds 0 gives the same)."""
    for k in (1e2, 1e3, 1e6):
        res, plate = _pressed_springs(contact_penalty_factor=k / SPRINGS_MEAN_DIAGONAL)
        u_b = -0.2 * k / (2.8 + k)
        assert set(res.contact_active["plate"]) == {0}
        np.testing.assert_allclose(res.state.x_um[:, 2], [1.0 + u_b, 0.95 + 0.8 * u_b], rtol=0, atol=1e-12)
        assert plane_force(res, plate)[2] == pytest.approx(-0.56 * k / (2.8 + k), rel=1e-9)
        assert plane_pulling_force_pN(res, plate) == 0.0
        rec = res.increments[-1]
        assert rec["contact_penetration_max_um"] == pytest.approx(0.56 / (2.8 + k), rel=1e-9)
        assert rec["iterations"] == 2 and rec["active_set_passes"] == 1
        assert 2 in res.constrained_dofs.tolist() and 5 not in res.constrained_dofs.tolist()  # B's z, not C's
        plain, _ = _pressed_springs(contact_penalty_factor=k / SPRINGS_MEAN_DIAGONAL, contact_status_rounds=0)
        assert plain.increments[-1]["residual_history_pN"] == rec["residual_history_pN"]


def test_penalty_stiffness_is_the_derivative_of_its_force():
    """PenaltyPlanes.forces: -df/du against central differences of f, for the sharp law away
    from its kink and for the rounded law inside and outside its band (w = 0.01 um)."""
    from endopipe.fem.contact import PenaltyPlanes

    x0 = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    # plate at z = 1 from above: penetrations 0.02, 0.003, -0.002, -0.02 um
    u = np.array([[0, 0, 0.02], [0, 0, 0.003], [0, 0, -0.002], [0, 0, -0.02]])
    for w in (0.0, 0.01):
        opt = SolverOptions(contact="penalty", contact_penalty_factor=1e4, contact_penalty_smoothing_um=w)
        penalty = PenaltyPlanes([RigidPlane("p", [0, 1, 2, 3], 2, -1, 1.0, 1.0)], {}, {}, opt)
        penalty.calibrate(np.ones(12))  # k = 1e4 pN/um
        state = State.initial(x0, 0).updated(u.reshape(-1))
        dofs, f, stiffness = penalty.forces(0.0, state)
        h = 1e-7
        for i, dof in enumerate(dofs):
            du = np.zeros(12)
            du[dof] = h
            fp = penalty.forces(0.0, state.updated(du))[1][i]
            fm = penalty.forces(0.0, state.updated(-du))[1][i]
            assert stiffness[i] == pytest.approx(-(fp - fm) / (2 * h), rel=1e-6, abs=1e-6), (w, i)
        assert np.all(f <= 0.0)  # side -1: the plate pushes down, never pulls
        if w == 0.0:
            np.testing.assert_allclose(f, [-200.0, -30.0, 0.0, 0.0])
        else:  # outside the band the sharp law; inside k (p + w/2)^2 / (2 w)
            np.testing.assert_allclose(f, [-200.0, -1e4 * 0.008**2 / 0.02, -1e4 * 0.003**2 / 0.02, 0.0])


def test_penalty_rounding_is_continuous_and_pushes_kw_over_8_at_the_plate():
    """The rounded law k (p + w/2)^2 / (2 w): k w / 8 at p = 0, equal to the sharp law k p and
    its slope k at p = w/2, and 0 with slope 0 at p = -w/2."""
    from endopipe.fem.contact import PenaltyPlanes

    k, w = 1e4, 0.01
    opt = SolverOptions(contact="penalty", contact_penalty_factor=k, contact_penalty_smoothing_um=w)
    penalty = PenaltyPlanes([RigidPlane("p", [0], 2, -1, 1.0, 1.0)], {}, {}, opt)
    penalty.calibrate(np.array([0.0, 0.0, -1.0]))  # k = factor x |K_zz|
    f, df = penalty._force_law(0, np.array([0.0, 0.5 * w - 1e-12, 0.5 * w + 1e-12, -0.5 * w + 1e-12, -0.5 * w - 1e-12]))
    np.testing.assert_allclose(f, [k * w / 8, k * w / 2, k * w / 2, 0.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(df, [k / 2, k, k, 0.0, 0.0], atol=1e-5)


def test_penalty_plate_force_tends_to_the_active_sets_as_the_penalty_grows():
    """The eighth ball (linear tets, 130 nodes) pressed by 0.2 um: the penalty plate's force
    differs from the exact active set's by O(1/k) (the plate stands F_node / k closer): each
    tenfold k cuts the difference by about ten, and no node pulls."""
    R = 5.0
    es, dm, st, sym, surface = ball_problem(R, 170.0, 368.3, h_fine=0.25, h_coarse=1.5, r_fine=0.5, order=1)
    plate = RigidPlane("top", surface, 2, -1, R, R - 0.2)
    step = LoadStep("down", dirichlet=[sym], contacts=[plate], n_increments=2)
    exact = plane_force(solve([es], dm, st, [step], SolverOptions(linear_solver="pardiso")), plate)[2]
    errors = []
    for factor in (10.0, 100.0, 1000.0):
        res = solve([es], dm, st, [step], SolverOptions(linear_solver="pardiso", contact="penalty",
                                                         contact_penalty_factor=factor))
        assert plane_pulling_force_pN(res, plate) == 0.0
        errors.append(abs(plane_force(res, plate)[2] - exact) / abs(exact))
    print("relative force differences", errors)
    assert errors[0] < 0.05
    assert 5.0 < errors[0] / errors[1] < 20.0 and 5.0 < errors[1] / errors[2] < 20.0


def test_augmented_lagrangian_reaches_the_active_set_answer_with_a_soft_penalty():
    """contact "augmented_lagrangian" on the two springs with k = 10 pN/um, so soft that the
    plain penalty keeps both nodes in (B 0.044 um deep): the Uzawa passes end on the active
    set's closed form (C released at z = 0.79, B on the plate, plate force -0.56 pN) to the
    penetration tolerance, with the multiplier of C back at 0."""
    tol = 1e-6
    factor = 10.0 / SPRINGS_MEAN_DIAGONAL
    plain, plate = _pressed_springs(contact_penalty_factor=factor)
    assert set(plain.contact_active["plate"]) == {0, 1}
    res, plate = _pressed_springs(contact="augmented_lagrangian", contact_penalty_factor=factor,
                                  contact_penetration_tol_um=tol)
    assert set(res.contact_active["plate"]) == {0}
    np.testing.assert_allclose(res.state.x_um[:, 2], [0.8, 0.79], rtol=0, atol=20 * tol)
    assert plane_force(res, plate)[2] == pytest.approx(-0.56, abs=10.0 * 20 * tol)
    rec = res.increments[-1]
    assert rec["contact_penetration_max_um"] <= 20 * tol
    assert 3 <= rec["active_set_passes"] <= 30


def test_augmented_lagrangian_ball_force_is_the_active_sets_to_the_tolerance():
    """The eighth ball pressed by 0.2 um in two increments: with k = 1e3 pN/um, where the plain
    penalty is 1.9% off, the augmented Lagrangian's plate force equals the exact active set's
    to 1e-4 of it (tolerance 1e-5 um) at every increment, and its contact patch is the same."""
    R = 5.0
    es, dm, st, sym, surface = ball_problem(R, 170.0, 368.3, h_fine=0.25, h_coarse=1.5, r_fine=0.5, order=1)
    plate = RigidPlane("top", surface, 2, -1, R, R - 0.2)
    step = LoadStep("down", dirichlet=[sym], contacts=[plate], n_increments=2, max_increment=0.5)
    runs = {}
    for contact in ("active_set", "augmented_lagrangian"):
        seen = []
        opt = SolverOptions(linear_solver="pardiso", contact=contact, contact_penalty_factor=10.0,
                            contact_penetration_tol_um=1e-5)
        solve([es], dm, st, [step], opt, on_increment=lambda rec, s, r: seen.append(
            (rec["load_fraction"], plane_force(r, plate)[2], set(r.contact_active["top"]))))
        runs[contact] = seen
    assert [lam for lam, _, _ in runs["active_set"]] == [lam for lam, _, _ in runs["augmented_lagrangian"]]
    for (_, exact, nodes), (_, force, touching) in zip(runs["active_set"], runs["augmented_lagrangian"]):
        assert force == pytest.approx(exact, rel=1e-4)
        assert touching == nodes


def test_the_penalty_config_keys_reach_the_solver_options():
    """solver.contact, contact_penalty_factor, contact_penalty_smoothing_um and
    contact_penetration_tol_um (config) -> SolverOptions; the default stays the active set."""
    from endopipe.config import load_config
    from endopipe.job.run import solver_options

    cfg = load_config(REPO / "config" / "ci.yaml")
    assert solver_options(cfg, lambda msg: None).contact == "active_set" == SolverOptions().contact
    cfg["solver"].update(contact="augmented_lagrangian", contact_penalty_factor=7.0,
                         contact_penalty_smoothing_um=0.002, contact_penetration_tol_um=3e-5)
    opt = solver_options(cfg, lambda msg: None)
    assert (opt.contact, opt.contact_penalty_factor, opt.contact_penalty_smoothing_um,
            opt.contact_penetration_tol_um) == ("augmented_lagrangian", 7.0, 0.002, 3e-5)


def test_penalty_leaves_held_plates_to_the_active_set_and_refuses_bad_options():
    """contact "penalty" is for frictionless plates: a held plate keeps its active set (C stays
    on it, pulled, as in test_held_plate_keeps_every_node_it_reached_and_may_pull); an unknown
    formulation or a penalty <= 0 is refused by name."""
    sets, dm, st, held = z_nodes(SPRINGS_Z0, SPRINGS_K)
    plate = RigidPlane("plate", [0, 1], 2, -1, 1.2, 0.8, "held")
    res = solve(sets, dm, st, [LoadStep("press", dirichlet=[held], contacts=[plate], n_increments=1)],
                SolverOptions(linear_solver="superlu", contact="penalty"))
    np.testing.assert_allclose(res.state.x_um[:, 2], [0.8, 0.8], atol=1e-12)
    assert res.residual[5] == pytest.approx(0.05, abs=1e-9)
    with pytest.raises(ValueError, match="SolverOptions.contact must be one of active_set, penalty, augmented_lagrangian"):
        SolverOptions(contact="lagrange")
    with pytest.raises(ValueError, match="contact_penalty_factor must be > 0"):
        _pressed_springs(contact_penalty_factor=0.0)


# ---- 6. the pseudo-viscous stabilisation on a coarse cell ---------------------------------------


def test_stabilization_is_negligible_against_the_plate_force(coarse_sphere_frame):
    """Suspended hybrid cell (config/ci.yaml with COARSE: linear tets, size factor 4) compressed
    by 20% in 4 increments with the job's solver options (run.solver_options: MT-network
    stabilisation, 1 pN/um) and pinned poles: at the end of every compression increment the
    largest pseudo-viscous force (curve column stabilization_force_max_pN) is below 1e-3 of
    the plate force.  Measured: 1.9e-4 at the first increment, 2e-5 to 5e-5 after."""
    from endopipe.config import load_config
    from endopipe.job.cases import run_case
    from endopipe.job.model import build_cell_model, load_mesh, load_topology
    from endopipe.job.run import solver_options

    cfg = load_config(REPO / "config" / "ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(compression=0.2, n_increments=4, prestress_increments=1)
    d = coarse_sphere_frame
    model = build_cell_model("suspended", cfg, load_mesh(d / "m.npz"), load_topology(d / "t.json"), "hybrid")
    options = solver_options(cfg, lambda msg: None, model)
    assert options.stabilization is not None
    out = run_case(model, "compression", cfg, options)
    rows = [r for r in out.curve if r["step"] == "compression"]
    assert len(rows) >= 4 and rows[-1]["deformation"] == pytest.approx(0.2)
    for r in rows:
        print(f"lam {r['load_fraction']:.3f}: plate force {r['force_pN']:.2f} pN, stabilisation "
              f"{r['stabilization_force_max_pN']:.3e} pN, ratio {r['stabilization_force_max_pN'] / r['force_pN']:.2e}")
        assert r["force_pN"] > 0
        assert r["stabilization_force_max_pN"] > 0  # the MT network is stabilised
        assert r["stabilization_force_max_pN"] < 1e-3 * r["force_pN"]
