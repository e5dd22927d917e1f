"""Periodic constraints u_slave = u_master + (F - I) a: pairing, elimination, closed forms.

Blocks of neo-Hookean tetrahedra (tests/test_solid.py's meshes), periodic in x, y (and z).
"""
import numpy as np
import pytest

from endopipe.fem.elements.spring import JunctionSpringSet
from endopipe.fem.newton import _Evaluator, solve
from endopipe.fem.periodic import PeriodicConstraints, PeriodicMeshError, pair_face_nodes
from endopipe.fem.state import DofMap, State
from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce, SolverOptions
from test_solid import G_PA, box_tet4, make_set, to_tet10

LENGTHS = (2.0, 3.0, 1.5)


def _at(x, axis, value):
    return np.flatnonzero(np.isclose(x[:, axis], value))


def block_pairs(x, lengths=LENGTHS, axes=(0, 1, 2)):
    """The face pairs of a box: the face X_i = L_i the slave of X_i = 0, a = L_i e_i."""
    return [pair_face_nodes(x, _at(x, i, lengths[i]), _at(x, i, 0.0), lengths[i] * np.eye(3)[i], f"x{i}=L / x{i}=0")
            for i in axes]


def block(kind="tet4", n=(2, 3, 2)):
    x, conn = box_tet4(n, LENGTHS)
    if kind == "tet10":
        x, conn, _ = to_tet10(x, conn)
    return x, conn


F_MACRO = np.array([[1.08, 0.05, 0.02], [-0.03, 0.94, 0.04], [0.01, 0.02, 1.06]])


# ---------------------------------------------------------------------------- pairing
def test_chains_at_edges_and_corners_resolve_to_one_master_per_class():
    x, _ = block()
    pc = PeriodicConstraints(x, block_pairs(x))
    corners = np.flatnonzero(np.all(np.isclose(x % np.array(LENGTHS), 0.0) | np.isclose(x, LENGTHS), axis=1))
    assert corners.size == 8
    assert set(pc.master_nodes[np.isin(pc.slave_nodes, corners)].tolist()) == {int(_at(x, 0, 0)[0])}  # the origin
    assert not np.isin(pc.master_nodes, pc.slave_nodes).any()
    # every offset a sum of lattice vectors
    steps = pc.offsets_um / np.array(LENGTHS)
    assert np.allclose(steps, np.round(steps)) and np.all(np.abs(steps).sum(axis=1) >= 1)


def test_a_mesh_that_is_not_periodic_is_refused_naming_the_face_pair():
    x, _ = block()
    bent = x.copy()
    bent[_at(x, 0, LENGTHS[0])[3], 1] += 1e-6
    with pytest.raises(PeriodicMeshError, match=r"x0=L / x0=0.*not periodic"):
        block_pairs(bent)
    with pytest.raises(PeriodicMeshError, match=r"face pair 'x1=L / x1=0'.*not periodic"):
        pair_face_nodes(x, _at(x, 1, LENGTHS[1]), _at(x, 1, 0.0), [0.0, 2.9, 0.0], "x1=L / x1=0")
    with pytest.raises(PeriodicMeshError, match=r"face pair 'x2=L / x2=0'.*1[0-9] and [0-9]+ nodes"):
        pair_face_nodes(x, _at(x, 2, LENGTHS[2]), _at(x, 1, 0.0), [0.0, 0.0, 1.5], "x2=L / x2=0")


# ---------------------------------------------------------------------------- closed forms
def _stretched(kind, axes=(0, 1, 2)):
    x, conn = block(kind)
    es, dm = make_set(x, conn)
    pc = PeriodicConstraints(x, block_pairs(x, axes=axes))
    origin = np.flatnonzero(np.all(np.isclose(x, 0.0), axis=1))
    pin = dm.translation_dofs(origin).ravel()
    step = LoadStep("stretch", dirichlet=[Dirichlet(pin, 0.0)], deformation_gradient=F_MACRO, n_increments=2)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-12),
                   periodic=pc)
    return x, es, pc, pin, result


@pytest.mark.parametrize("kind", ["tet4", "tet10"])
def test_a_homogeneous_periodic_block_takes_the_affine_field_exactly(kind):
    """u = (F - I) X everywhere to 1e-10 um, no reaction at the pin, and the seam forces of
    the homogeneous stress equal and opposite on each face pair's nodes."""
    x, es, pc, pin, result = _stretched(kind)
    np.testing.assert_allclose(result.state.u_um, x @ (F_MACRO - np.eye(3)).T, atol=1e-10, rtol=0)
    assert np.abs(result.reaction(pin)).max() < 1e-9
    assert pc.violation_um(result.state, F_MACRO) < 1e-12
    np.testing.assert_allclose(result.deformation_gradient, F_MACRO)
    seam = pc.seam_forces_pN(result.element_sets, result.state, result.load)
    assert np.abs(seam).max() > 1.0  # the stress is carried across the seams ...
    f_int = np.zeros(result.dofmap.n_dofs)
    fe, _ = es.evaluate(result.state, {})
    np.add.at(f_int, es.dofs, fe)
    pairs_sum = f_int.reshape(-1, 3)
    np.add.at(pairs_sum, pc.master_nodes, pairs_sum[pc.slave_nodes])  # ... and balanced by the master sides
    assert np.abs(pairs_sum[pc.master_nodes]).max() < 1e-8


def test_leaving_a_face_pair_out_breaks_the_affine_field():
    x, _, _, _, result = _stretched("tet4", axes=(0, 1))
    assert np.abs(result.state.u_um - x @ (F_MACRO - np.eye(3)).T).max() > 1e-3


def test_a_periodic_slab_under_a_shear_traction_is_in_simple_shear():
    """Slab bonded at z = 0, periodic in x and y, uniform traction tau e_x on top: the infinite
    slab's u_x = tau z / G (neo-Hookean simple shear: P_xz = G gamma exactly; the Poynting
    stress G gamma^2 / 3 it leaves unbalanced moves u by O(gamma^3))."""
    x, conn = block("tet10", n=(3, 2, 3))
    es, dm = make_set(x, conn)
    pc = PeriodicConstraints(x, block_pairs(x, axes=(0, 1)))
    tau_Pa = 2.0
    top = _at(x, 2, LENGTHS[2])
    # consistent nodal forces of a uniform traction on the tet10 top faces: tri6 corners 0, mid-edges A/3
    faces = _top_tri6(x, conn, LENGTHS[2])
    area = 0.5 * np.linalg.norm(np.cross(x[faces[:, 1]] - x[faces[:, 0]], x[faces[:, 2]] - x[faces[:, 0]]), axis=1)
    share = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]) / 3.0
    fx = np.zeros(len(x))
    np.add.at(fx, faces, tau_Pa * area[:, None] * share[None, :])
    assert fx.sum() == pytest.approx(tau_Pa * LENGTHS[0] * LENGTHS[1])
    bottom = dm.translation_dofs(_at(x, 2, 0.0)).ravel()
    bottom = bottom[~pc.slave_mask(dm.n_dofs)[bottom]]
    step = LoadStep("shear", dirichlet=[Dirichlet(bottom, 0.0)], forces=[NodalForce(3 * top, fx[top])], n_increments=1)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-12),
                   periodic=pc)
    gamma = tau_Pa / G_PA
    u = result.state.u_um
    np.testing.assert_allclose(u[:, 0], gamma * x[:, 2], atol=5 * gamma**3 * LENGTHS[2])
    assert np.abs(u[:, 1]).max() < 5 * gamma**3 * LENGTHS[2]
    assert result.reaction(bottom[0::3]).sum() == pytest.approx(-tau_Pa * LENGTHS[0] * LENGTHS[1], rel=1e-9)


def _top_tri6(x, conn10, z_top):
    """(n, 6) tri6 faces of the tet10 mesh on z = z_top (corners, then mid-edges 01, 12, 20)."""
    faces = []
    local = [(0, 1, 2, 4, 5, 6), (0, 1, 3, 4, 8, 7), (1, 2, 3, 5, 9, 8), (0, 2, 3, 6, 9, 7)]
    for f in local:
        tri = conn10[:, f]
        on_top = np.all(np.isclose(x[tri[:, :3], 2], z_top), axis=1)
        faces.append(tri[on_top])
    return np.concatenate(faces)


def test_periodic_constraints_compose_with_a_plate_and_supports():
    """Block periodic in x and y under F = diag(1.05, 0.98, .), its bottom held in z, pressed by a
    frictionless plate from Z = 1.5 to 1.2 (the plate's candidates: the top's masters): the
    homogeneous F = diag(1.05, 0.98, 0.8), the plate force P33 x the reference area."""
    from endopipe.fem.contact import RigidPlane, plane_force
    from endopipe.fem.materials import NeoHookean
    from test_solid import K_PA

    x, conn = block("tet10")
    es, dm = make_set(x, conn)
    pc = PeriodicConstraints(x, block_pairs(x, axes=(0, 1)))
    masters = np.setdiff1d(np.arange(len(x)), pc.slave_nodes)
    bottom = np.intersect1d(_at(x, 2, 0.0), masters)
    top = np.intersect1d(_at(x, 2, LENGTHS[2]), masters)
    origin = np.flatnonzero(np.all(np.isclose(x, 0.0), axis=1))
    macro = np.diag([1.05, 0.98, 1.0])
    plate = RigidPlane("plate", top, axis=2, side=-1, start_um=1.6, end_um=1.2)
    step = LoadStep("press", dirichlet=[Dirichlet(3 * bottom + 2, 0.0), Dirichlet(3 * origin[:, None] + np.arange(2), 0.0)],
                    contacts=[plate], deformation_gradient=macro, n_increments=4)
    result = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-11),
                   periodic=pc)
    f_exact = np.diag([1.05, 0.98, 1.2 / LENGTHS[2]])
    np.testing.assert_allclose(result.state.u_um, x @ (f_exact - np.eye(3)).T, atol=1e-9)
    p33 = NeoHookean(G_PA, K_PA).first_piola(f_exact[None])[0, 2, 2]
    assert plane_force(result, plate)[2] == pytest.approx(p33 * LENGTHS[0] * LENGTHS[1], rel=1e-8)
    # a plate that would hold a slave node is refused, naming the face pair
    all_top = _at(x, 2, LENGTHS[2])
    step.contacts = [RigidPlane("plate", all_top, axis=2, side=-1, start_um=1.6, end_um=1.2)]
    with pytest.raises(ValueError, match=r"a plate.*periodic slaves.*face pair"):
        solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu"), periodic=pc)


# ---------------------------------------------------------------------------- tangent
def test_the_constrained_tangent_is_the_derivative_of_the_constrained_residual():
    """T^T K T against central differences of T^T R(T u_r + g), with a spring across the seam."""
    x, conn = block("tet10", n=(2, 2, 1))
    es, dm = make_set(x, conn)
    pc = PeriodicConstraints(x, block_pairs(x, axes=(0, 1)))
    a, b = 0, int(_at(x, 0, LENGTHS[0])[0])
    pair = np.array([[a, b]])
    springs = JunctionSpringSet("seam springs", pair, dm.solid_element_dofs(pair), 50.0, 20.0, np.array([[1.0, 0.0, 0.0]]))
    ev = _Evaluator([es, springs], dm, pc)
    rng = np.random.default_rng(3)
    u = pc.expand(0.05 * rng.standard_normal(dm.n_dofs))  # a state the constraints hold (F = I)
    state = State(x, u.reshape(-1, 3), np.zeros((0, 3, 3)))
    state = pc.moved_affinely(state, F_MACRO - np.eye(3))
    _, _, data = ev.evaluate(state, {})
    k = ev.pattern.matrix(data).toarray()
    free = ~pc.slave_mask(dm.n_dofs)
    v = pc.expand(np.where(free, rng.standard_normal(dm.n_dofs), 0.0))
    h = 1e-6
    r_plus, _, _ = ev.evaluate(state.updated(h * v), {}, with_tangent=False)
    r_minus, _, _ = ev.evaluate(state.updated(-h * v), {}, with_tangent=False)
    fd = (r_plus - r_minus) / (2 * h)
    np.testing.assert_allclose((k @ np.where(free, v, 0.0))[free], fd[free], rtol=1e-6, atol=1e-6 * np.abs(fd).max())
    assert np.abs(fd[~free]).max() == 0.0  # the slave rows are empty: their forces are the masters'


# ---------------------------------------------------------------------------- bad input
def test_a_prescribed_slave_node_is_an_error_naming_the_face_pair():
    x, conn = block()
    es, dm = make_set(x, conn)
    pc = PeriodicConstraints(x, block_pairs(x, axes=(0, 1)))
    bottom = dm.translation_dofs(_at(x, 2, 0.0)).ravel()  # slaves included
    step = LoadStep("held", dirichlet=[Dirichlet(bottom, 0.0)])
    with pytest.raises(ValueError, match=r"periodic slaves.*face pair 'x0=L / x0=0'.*prescribe its master"):
        solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu"), periodic=pc)


def test_a_deformation_gradient_without_periodic_constraints_is_refused():
    x, conn = block()
    es, dm = make_set(x, conn)
    step = LoadStep("stretch", deformation_gradient=F_MACRO)
    with pytest.raises(ValueError, match="periodic constraints' load"):
        solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu"))


def test_dofmap_with_rotations_keeps_slave_rotations_free():
    x, _ = block()
    dm = DofMap(len(x), np.arange(len(x)))
    pc = PeriodicConstraints(x, block_pairs(x))
    alias = pc.alias(dm.n_dofs)
    rot = np.arange(3 * len(x), dm.n_dofs)
    assert np.array_equal(alias[rot], rot)
