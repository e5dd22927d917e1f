"""Post-processing and VTU output on a hand-built unit cube (6 Kuhn tetrahedra, tet10 or tet4).

Homogeneous deformations x = F X are reproduced exactly by both elements, so every check has a
closed form:

- F = diag(l1, l2, l3): principal log strains ln(l), volume det F V0;
- simple shear x += g z: eps1 = -eps3 = asinh(g / 2), gamma_xz = atan(g), volume V0;
- tension-only trusses N = EA (eps - s eps0), 0 where negative (slack);
- a beam with one end rotated by a small theta: end moments 2EI/L theta, 4EI/L theta;
- reactions of a homogeneous neo-Hookean stress on the top face z = 1: sum f_z = P_zz x area.
"""
from itertools import permutations
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from endopipe.job import post
from endopipe.fem.elements.beam import BeamElementSet, tube_section
from endopipe.fem.elements.quadrature import tet_rule
from endopipe.fem.elements.solid import SolidElementSet
from endopipe.fem.elements.truss import TrussElementSet
from endopipe.job.model import CellModel
from endopipe.fem.state import DofMap, State, rotation_matrix
from endopipe.job.vtu import CELL_FIELDS, write_state_vtu

G_PA, K_PA = 170.0, 2770.0
EA_AF, EPS0_AF = 3.50e4, -0.24
EA_IF, EPS0_IF = 1.57e5, 0.20
MT = tube_section(0.025, 0.017)
E_MT = 1.2e9


def corner(i, j, k):
    return i + 2 * j + 4 * k


def cube_mesh(order):
    """Unit cube: points, tets (VTK order, positive), tet_region (3 cytoplasm, 3 nucleus), tris."""
    pts = [np.array([i, j, k], float) for k in (0, 1) for j in (0, 1) for i in (0, 1)]
    tets = []
    for perm in permutations(range(3)):  # Kuhn: 0 -> e_a -> e_a + e_b -> (1, 1, 1)
        path, p = [np.zeros(3, int)], np.zeros(3, int)
        for ax in perm:
            p = p.copy()
            p[ax] = 1
            path.append(p)
        t = [corner(*q) for q in path]
        X = np.array([pts[n] for n in t])
        if np.linalg.det((X[1:] - X[0]).T) < 0:
            t[1], t[2] = t[2], t[1]
        tets.append(t)
    tets = np.array(tets)
    faces = {}
    for t in tets:
        for f in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
            key = tuple(sorted(t[list(f)]))
            faces[key] = faces.get(key, 0) + 1
    tris = np.array([f for f, c in faces.items() if c == 1])
    if order == 2:
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                mid[key] = len(pts)
                pts.append(0.5 * (pts[a] + pts[b]))
            return mid[key]

        edges = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)]
        tets = np.array([list(t) + [m(t[a], t[b]) for a, b in edges] for t in tets])
        tris = np.array([list(t) + [m(t[0], t[1]), m(t[1], t[2]), m(t[2], t[0])] for t in tris])
    region = np.array([1, 1, 1, 2, 2, 2], np.int32)
    return np.array(pts), tets, region, tris


def cube_model(order=2, with_csk=True):
    """CellModel of the cube: solids, AF/IF trusses between corners, a 2-element MT along x at
    y = 1, z = 0 through one extra (non-mesh) node, 4 focal adhesions."""
    pts, tets, region, tris = cube_mesh(order)
    n_mesh = len(pts)
    extra = np.array([[0.5, 1.0, 0.0]])
    x0 = np.vstack([pts, extra]) if with_csk else pts
    families = {}
    if with_csk:
        mt_conn = np.array([[corner(0, 1, 0), n_mesh], [n_mesh, corner(1, 1, 0)]])
        dm = DofMap(len(x0), np.unique(mt_conn))
    else:
        dm = DofMap(len(x0), np.zeros(0, np.int64))
    sets = []
    for rid, name in ((1, "cytoplasm"), (2, "nucleus")):
        conn = tets[region == rid]
        sets.append(SolidElementSet(name, conn, x0, dm.solid_element_dofs(conn), G_PA, K_PA))
    topology, topo_node = None, np.zeros(0, np.int64)
    if with_csk:
        af = np.array([[corner(0, 0, 0), corner(1, 0, 0)], [corner(0, 0, 0), corner(0, 0, 1)]])
        itf = np.array([[corner(0, 0, 0), corner(0, 1, 0)], [corner(0, 1, 1), corner(1, 1, 1)]])
        families["AF"] = TrussElementSet("AF", af, x0, dm.solid_element_dofs(af), EA_AF, EPS0_AF)
        families["IF"] = TrussElementSet("IF", itf, x0, dm.solid_element_dofs(itf), EA_IF, EPS0_IF)
        families["MT"] = BeamElementSet("MT", mt_conn, x0, dm.beam_element_dofs(mt_conn), dm.rot_index_of_node[mt_conn],
                                        E_MT, E_MT / 2.6, MT.area_um2, MT.second_moment_um4, MT.polar_moment_um4)
        sets += list(families.values())
        fa_corners = [corner(1, 0, 0), corner(0, 1, 0), corner(0, 0, 1), corner(1, 1, 1)]
        topo_node = np.array(fa_corners + [n_mesh])
        topology = {
            "nodes": {"coordinates_um": x0[topo_node].tolist(), "kind": ["fa"] * 4 + ["mt"]},
            "focal_adhesions": [0, 1, 2, 3],
        }
    mesh = {"points_um": pts, "tets": tets, "tet_region": region, "surface_tris": tris}
    return CellModel("cube", "hybrid", dm, State.initial(x0, dm.n_rot), sets, mesh, topology, topo_node, families)


def deformed(model, F):
    st = model.state0.copy()
    st.u_um = st.x0_um @ (np.asarray(F, float) - np.eye(3)).T
    return st


def shear(g):
    F = np.eye(3)
    F[0, 2] = g
    return F


ORDERS = pytest.mark.parametrize("order", [2, 1], ids=["tet10", "tet4"])


# ---------------------------------------------------------------------------- continuum
@ORDERS
def test_nucleus_strains_diagonal_stretch_are_log_stretches(order):
    model = cube_model(order)
    l = np.array([1.2, 0.9, 0.7])
    r = post.nucleus_strains(model, deformed(model, np.diag(l)))
    assert r["nucleus_max_eps1"] == pytest.approx(np.log(1.2), abs=1e-12)
    assert r["nucleus_min_eps3"] == pytest.approx(np.log(0.7), abs=1e-12)
    assert r["nucleus_eps1_p99"] == pytest.approx(np.log(1.2), abs=1e-12)
    assert r["nucleus_eps3_p01"] == pytest.approx(np.log(0.7), abs=1e-12)
    np.testing.assert_allclose(r["eps1_log_max"], np.log(1.2), atol=1e-12)
    np.testing.assert_allclose(r["eps3_log_min"], np.log(0.7), atol=1e-12)
    np.testing.assert_allclose(r["J"], l.prod(), rtol=1e-12)
    assert r["eps1_log_max"].shape == (3,)
    assert r["nucleus_volume0_um3"] == pytest.approx(0.5, rel=1e-12)  # 3 of 6 Kuhn tets
    assert r["nucleus_volume_um3"] == pytest.approx(0.5 * l.prod(), rel=1e-12)


@ORDERS
def test_simple_shear_strains(order):
    model = cube_model(order)
    g = 0.5
    st = deformed(model, shear(g))
    r = post.nucleus_strains(model, st)
    # stretches of simple shear: sqrt(1 + g^2/4) +- g/2, ln of which is +- asinh(g/2)
    assert r["nucleus_max_eps1"] == pytest.approx(np.arcsinh(g / 2), abs=1e-12)
    assert r["nucleus_min_eps3"] == pytest.approx(-np.arcsinh(g / 2), abs=1e-12)
    s = post.cytoplasm_shear_strain(model, st, plane=(0, 2))
    assert s["cytoplasm_max_shear_strain"] == pytest.approx(np.arctan(g), abs=1e-12)
    assert s["cytoplasm_shear_strain_p99"] == pytest.approx(np.arctan(g), abs=1e-12)
    assert s["cytoplasm_max_shear_strain_signed"] == pytest.approx(np.arctan(g), abs=1e-12)
    assert all(isinstance(v, float) for k, v in s.items() if np.isscalar(v))
    np.testing.assert_allclose(s["shear_strain_abs_max"], np.arctan(g), atol=1e-12)
    assert post.cytoplasm_shear_strain(model, st, plane="xz")["cytoplasm_max_shear_strain"] == pytest.approx(np.arctan(g))
    assert post.cytoplasm_shear_strain(model, st, plane=(0, 1))["cytoplasm_max_shear_strain"] == pytest.approx(0.0, abs=1e-12)
    # the opposite shear: magnitude the same, sign kept in the signed value
    s_neg = post.cytoplasm_shear_strain(model, deformed(model, shear(-g)))
    assert s_neg["cytoplasm_max_shear_strain"] == pytest.approx(np.arctan(g), abs=1e-12)
    assert s_neg["cytoplasm_max_shear_strain_signed"] == pytest.approx(-np.arctan(g), abs=1e-12)
    with pytest.raises(ValueError):
        post.cytoplasm_shear_strain(model, st, plane=(2, 2))


def test_nonhomogeneous_shear_extremes_at_quadrature_points():
    """u_x = a z^2 (exact in tet10): F_xz = 2 a z, so eps1 = asinh(a z) at each point."""
    model = cube_model(2)
    a = 0.4
    st = model.state0.copy()
    st.u_um = np.zeros_like(st.x0_um)
    st.u_um[:, 0] = a * st.x0_um[:, 2] ** 2
    r = post.nucleus_strains(model, st)
    # quadrature points of the (straight-sided) nucleus tets: X = X_0 + (X_k - X_0) xi_k
    nuc = post.element_set(model, "nucleus")
    xi, _ = tet_rule(2)
    V = st.x0_um[nuc.conn[:, :4]]
    Xq = V[:, None, 0] + np.einsum("qk,ekj->eqj", xi, V[:, 1:] - V[:, :1])
    zq = Xq[..., 2]
    assert r["nucleus_max_eps1"] == pytest.approx(np.arcsinh(a * zq.max()), rel=1e-12)
    assert r["nucleus_min_eps3"] == pytest.approx(-np.arcsinh(a * zq.max()), rel=1e-12)
    np.testing.assert_allclose(r["eps1_log_max"], np.arcsinh(a * zq.max(axis=1)), rtol=1e-12)
    at = r["nucleus_max_eps1_at_um"]  # a quadrature point of greatest z (there are ties)
    assert at[2] == pytest.approx(zq.max(), abs=1e-12)
    assert np.min(np.linalg.norm(Xq.reshape(-1, 3) - at, axis=1)) < 1e-12


def test_weighted_percentile_closed_forms():
    v, w = [4.0, 1.0, 3.0, 2.0], [0.4, 0.1, 0.3, 0.2]  # sorted: 1, 2, 3, 4; CDF .1 .3 .6 1
    assert post.weighted_percentile(v, w, 0) == 1.0
    assert post.weighted_percentile(v, w, 10) == 1.0
    assert post.weighted_percentile(v, w, 10.001) == 2.0
    assert post.weighted_percentile(v, w, 50) == 3.0
    assert post.weighted_percentile(v, w, 99) == 4.0
    assert post.weighted_percentile(v, w, 100) == 4.0
    rng = np.random.default_rng(3)
    x = rng.normal(size=97)
    for q in (1, 25, 50, 99):
        assert post.weighted_percentile(x, np.ones_like(x), q) == np.percentile(x, q, method="inverted_cdf")
    assert np.isnan(post.weighted_percentile([], [], 50))
    with pytest.raises(ValueError):
        post.weighted_percentile([1.0], [1.0, 2.0], 50)


@ORDERS
def test_volume_height_and_fa_displacements(order):
    model = cube_model(order)
    l = np.array([1.3, 0.8, 0.6])
    st = deformed(model, np.diag(l))
    assert post.cell_volume_um3(model, st) == pytest.approx(l.prod(), rel=1e-12)
    assert post.cell_volume_um3(model, deformed(model, shear(0.7))) == pytest.approx(1.0, rel=1e-12)
    assert post.cell_height_um(model, st) == pytest.approx(0.6, rel=1e-12)
    assert post.cell_height_um(model, deformed(model, shear(0.7)), axis="x") == pytest.approx(1.7, rel=1e-12)
    fa = [corner(1, 0, 0), corner(0, 1, 0), corner(0, 0, 1), corner(1, 1, 1)]
    np.testing.assert_array_equal(post.fa_nodes(model), fa)
    expected = np.linalg.norm(model.state0.x0_um[fa] * (l - 1.0), axis=1)
    np.testing.assert_allclose(post.fa_displacements_um(model, st), expected, rtol=1e-12)
    # without "focal_adhesions", the nodes of kind "fa" are used
    del model.topology["focal_adhesions"]
    np.testing.assert_array_equal(post.fa_nodes(model), fa)


def test_no_nucleus_gives_nan():
    model = cube_model(1)
    model.element_sets = [es for es in model.element_sets if es.name != "nucleus"]
    r = post.nucleus_strains(model, model.state0)
    assert np.isnan(r["nucleus_max_eps1"]) and r["eps1_log_max"].size == 0


# ---------------------------------------------------------------------------- filaments
def test_filament_table_forces_slack_and_beam():
    model = cube_model(2)
    l = np.array([1.25, 1.1, 0.7])
    st = deformed(model, np.diag(l))
    t = post.filament_table(model, st, {"prestrain_scale": 1.0})
    assert list(t.columns) == post.FILAMENT_COLUMNS
    assert list(t["family"]) == ["AF", "AF", "IF", "IF", "MT", "MT"]
    af, itf, mt = (t[t.family == f].reset_index(drop=True) for f in ("AF", "IF", "MT"))
    # AF along x: eps 0.25 -> N = EA (0.25 + 0.24); AF along z: eps -0.3 < -0.24 -> slack
    np.testing.assert_allclose(af.strain, [0.25, -0.3], atol=1e-12)
    np.testing.assert_allclose(af.force_pN, [EA_AF * 0.49, 0.0], rtol=1e-12)
    assert af.slack.tolist() == [False, True]
    # IF along y: eps 0.1 < eps0 0.2 -> slack; IF along x: N = EA (0.25 - 0.2)
    np.testing.assert_allclose(itf.force_pN, [0.0, EA_IF * 0.05], rtol=1e-10)
    assert itf.slack.tolist() == [True, False]
    np.testing.assert_allclose(itf.length0_um, 1.0)
    np.testing.assert_allclose(itf.length_um, [1.1, 1.25], rtol=1e-12)
    assert t.loc[t.family != "MT", "axial_force_pN"].isna().all()
    # MT along x, straight, unrotated: axial N = EA (l1 - 1), no bending
    np.testing.assert_allclose(mt.axial_force_pN, E_MT * MT.area_um2 * 0.25, rtol=1e-10)
    np.testing.assert_allclose(mt.force_pN, mt.axial_force_pN)
    np.testing.assert_allclose(mt[["bending_moment_a_pN_um", "bending_moment_b_pN_um"]], 0.0, atol=1e-9)
    assert mt.slack.isna().all()
    np.testing.assert_array_equal(mt.node_a, [corner(0, 1, 0), model.n_mesh_nodes])
    # half the prestrain: AF force EA (0.25 + 0.12)
    t_half = post.filament_table(model, st, {"prestrain_scale": 0.5})
    assert t_half.force_pN.iloc[0] == pytest.approx(EA_AF * 0.37, rel=1e-12)

    s = post.filament_summary(t)
    assert s.loc["AF", "n_slack"] == 1 and s.loc["IF", "n_slack"] == 1 and s.loc["MT", "n_slack"] == 0
    assert s.loc["AF", "n_elements"] == 2 and s.loc["AF", "n_taut"] == 1
    assert s.loc["AF", "max_force_pN"] == pytest.approx(EA_AF * 0.49)
    assert s.loc["IF", "min_force_pN"] == 0.0
    assert np.isnan(s.loc["AF", "max_abs_bending_moment_pN_um"])


def test_beam_end_moments_in_table():
    """Node b of the second MT element rotated by theta about z, no displacement:
    small rotation, linear Euler-Bernoulli end moments M_a = 2EI/L theta, M_b = 4EI/L theta (to
    O(theta^2) = 1e-4 relative, whichever local rotation measure the corotational beam uses)."""
    model = cube_model(1)
    st = model.state0.copy()
    theta = 0.01
    kb = model.dofmap.rot_index_of_node[corner(1, 1, 0)]
    st.rot[kb] = rotation_matrix(np.array([0.0, 0.0, theta]))
    mt = post.filament_table(model, st).query("family == 'MT'").reset_index(drop=True)
    EI, L = E_MT * MT.second_moment_um4, 0.5
    np.testing.assert_allclose(mt.bending_moment_a_pN_um, [0.0, 2 * EI / L * theta], rtol=1e-4, atol=1e-12)
    np.testing.assert_allclose(mt.bending_moment_b_pN_um, [0.0, 4 * EI / L * theta], rtol=1e-4, atol=1e-12)
    assert post.filament_summary(post.filament_table(model, st)).loc["MT", "max_abs_bending_moment_pN_um"] == \
        pytest.approx(4 * EI / L * theta, rel=1e-4)


def test_filament_table_without_cytoskeleton():
    model = cube_model(1, with_csk=False)
    t = post.filament_table(model, model.state0)
    assert t.empty and list(t.columns) == post.FILAMENT_COLUMNS
    assert post.filament_summary(t).empty
    assert post.fa_displacements_um(model, model.state0).size == 0


# ---------------------------------------------------------------------------- reactions
def test_reaction_sum_hand_made_residual():
    r = np.arange(30, dtype=float)
    assert post.reaction_sum(SimpleNamespace(residual=r), [0, 2], 1) == 1.0 + 7.0
    assert post.reaction_sum(r, [3], "z") == 11.0
    assert post.reaction_sum(r, [1, 1, 4], 0) == 3.0 + 12.0  # each node counted once
    with pytest.raises(ValueError):
        post.reaction_sum(r, [10], 0)
    with pytest.raises(ValueError):
        post.reaction_sum(r, [0], 3)


@ORDERS
def test_reaction_sum_of_homogeneous_stress_is_traction_times_area(order):
    """sum over the top face of f_int,z = P_zz * 1 um^2 for diagonal F (P diagonal), with
    P = G J^(-2/3) (F - I1/3 F^-T) + K J (J - 1) F^-T (W = G/2 (I1bar - 3) + K/2 (J - 1)^2)."""
    model = cube_model(order, with_csk=False)
    l = np.array([0.95, 0.97, 1.2])
    st = deformed(model, np.diag(l))
    f = np.zeros(model.dofmap.n_dofs)
    for es in post.solid_sets(model):
        np.add.at(f, es.dofs, es.internal_forces(st))
    F, J = np.diag(l), l.prod()
    Finv_T = np.linalg.inv(F).T
    P = G_PA * J ** (-2 / 3) * (F - np.trace(F.T @ F) / 3 * Finv_T) + K_PA * J * (J - 1) * Finv_T
    x0 = model.state0.x0_um
    top = np.flatnonzero(np.isclose(x0[:, 2], 1.0))
    bottom = np.flatnonzero(np.isclose(x0[:, 2], 0.0))
    res = SimpleNamespace(residual=f)
    assert post.reaction_sum(res, top, 2) == pytest.approx(P[2, 2], rel=1e-10)
    assert post.reaction_sum(res, bottom, 2) == pytest.approx(-P[2, 2], rel=1e-10)
    assert post.reaction_sum(res, top, 0) == pytest.approx(0.0, abs=1e-9 * abs(P[2, 2]))


# ---------------------------------------------------------------------------- VTU
@ORDERS
def test_vtu_round_trip(order, tmp_path):
    import meshio

    model = cube_model(order)
    l = np.array([1.25, 1.1, 0.7])
    st = deformed(model, np.diag(l))
    n_cyt = len(post.element_set(model, "cytoplasm").conn)
    path = tmp_path / "out" / "state.vtu"
    write_state_vtu(path, model, st, {"prestrain_scale": 1.0},
                    extra_cell_data={"marker": {"cytoplasm": np.arange(n_cyt, dtype=float)}})
    assert sorted(p.name for p in path.parent.iterdir()) == ["state.vtu"]  # no temporary left
    m = meshio.read(path)
    np.testing.assert_allclose(m.points, model.state0.x0_um)
    assert m.points.shape[0] == model.n_mesh_nodes + 1  # the MT inner node after the mesh nodes
    np.testing.assert_allclose(m.point_data["displacement_um"], st.u_um)
    tet, tri = ("tetra10", "triangle6") if order == 2 else ("tetra", "triangle")
    types = [b.type for b in m.cells]
    assert types == [tet, tri, "line"]
    cells = {b.type: b.data for b in m.cells}
    np.testing.assert_array_equal(cells[tet], np.vstack([es.conn for es in post.solid_sets(model)]))
    np.testing.assert_array_equal(cells[tri], model.mesh["surface_tris"])
    np.testing.assert_array_equal(cells["line"], np.vstack([model.families[f].conn for f in ("AF", "IF", "MT")]))
    assert set(m.cell_data) == {"region", "marker", *CELL_FIELDS}
    data = {k: np.concatenate(v) for k, v in m.cell_data.items()}
    n_tri = len(model.mesh["surface_tris"])
    np.testing.assert_array_equal(data["region"], [1] * 3 + [2] * 3 + [3] * n_tri + [4, 4, 6, 6, 7, 7])
    np.testing.assert_allclose(data["eps1_log_max"][:6], np.log(1.25), atol=1e-12)
    np.testing.assert_allclose(data["eps3_log_min"][:6], np.log(0.7), atol=1e-12)
    np.testing.assert_allclose(data["J"][:6], l.prod(), rtol=1e-12)
    assert np.isnan(data["eps1_log_max"][6:]).all() and np.isnan(data["force_pN"][:6 + n_tri]).all()
    table = post.filament_table(model, st)
    np.testing.assert_allclose(data["force_pN"][6 + n_tri:], table.force_pN, rtol=1e-12)
    np.testing.assert_array_equal(data["slack"][6 + n_tri:6 + n_tri + 4], [0, 1, 1, 0])
    assert np.isnan(data["slack"][-2:]).all()
    np.testing.assert_allclose(data["marker"][:n_cyt], np.arange(n_cyt))
    assert np.isnan(data["marker"][n_cyt:]).all()


def test_vtu_bad_extra_field_leaves_no_file(tmp_path):
    model = cube_model(1)
    path = tmp_path / "state.vtu"
    with pytest.raises(ValueError, match="marker"):
        write_state_vtu(path, model, model.state0, extra_cell_data={"marker": {"nucleus": np.zeros(99)}})
    with pytest.raises(ValueError, match="not in the file"):
        write_state_vtu(path, model, model.state0, extra_cell_data={"marker": {"AB": np.zeros(1)}})
    assert list(tmp_path.iterdir()) == []


def test_state_summary_scalars():
    model = cube_model(2)
    st = deformed(model, shear(0.3))
    s = post.state_summary(model, st, {"prestrain_scale": 1.0}, shear_plane="xz")
    assert s["cytoplasm_max_shear_strain"] == pytest.approx(np.arctan(0.3))
    assert s["cell_volume_um3"] == pytest.approx(1.0)
    assert {"AF_n_slack", "IF_n_slack", "MT_max_force_pN", "nucleus_eps1_p99"} <= set(s)
    assert all(np.ndim(v) == 0 for v in s.values())
    assert isinstance(pd.Series(s), pd.Series)


def test_cross_section_of_a_faceted_surface():
    """The section through the centre of an octahedron with vertices at +-1 on the axes is the
    square of diagonal 2 (area 2), with the equator's vertices lying in the plane; at z = 0.5 the
    square of area 0.5; the same surface as tri6 with straight edges gives the same."""
    from types import SimpleNamespace

    from endopipe.job.post import cross_section_area_um2

    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    tris = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    octa = SimpleNamespace(state0=SimpleNamespace(x0_um=v), mesh={"surface_tris": tris})
    assert cross_section_area_um2(octa, axis=2) == pytest.approx(2.0, rel=1e-12)
    assert cross_section_area_um2(octa, axis=2, level_um=0.5) == pytest.approx(0.5, rel=1e-12)  # (1 - z)^2 * 2
    assert cross_section_area_um2(octa, axis=0) == pytest.approx(2.0, rel=1e-12)
    # tri6: mid-edge nodes at the edge midpoints, vertices 0-2, then (0,1), (1,2), (2,0)
    edges = {}
    x6 = list(v)
    conn6 = []
    for t in tris:
        mids = []
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            key = (min(a, b), max(a, b))
            if key not in edges:
                edges[key] = len(x6)
                x6.append(0.5 * (v[a] + v[b]))
            mids.append(edges[key])
        conn6.append([*t, *mids])
    octa6 = SimpleNamespace(state0=SimpleNamespace(x0_um=np.array(x6)), mesh={"surface_tris": np.array(conn6)})
    assert cross_section_area_um2(octa6, axis=2) == pytest.approx(2.0, rel=1e-12)


def test_prestress_network_summary_and_bonded_focal_adhesions():
    """The prestress retained by the AFs (mean force over EA |eps0|), the MTs' compression, and
    the FAs tied at the end, on a hand-made network whose answers are counted by hand."""
    from types import SimpleNamespace

    from endopipe.job.post import fa_bonded_count, prestress_network_summary

    af = SimpleNamespace(EA_pN=np.array([100.0, 200.0]), prestrain=np.array([-0.1, -0.05]))
    mt = SimpleNamespace()
    model = SimpleNamespace(families={"AF": af, "MT": mt},
                            topology={"families": {"MT": {"filament": [0, 0, 1, 1, 2]}}, "focal_adhesions": [0, 1, 2]},
                            topology_node=np.array([4, 7, 9]), dofmap=SimpleNamespace(n_dofs=30))
    table = pd.DataFrame({"family": ["AF", "AF", "MT", "MT", "MT", "MT", "MT"],
                          "force_pN": [5.0, 2.5, -2.0, 1.0, 3.0, -1.0, -0.5],
                          "axial_force_pN": [np.nan, np.nan, -2.0, 1.0, 3.0, -1.0, -0.5]})
    got = prestress_network_summary(model, table)
    # AFs: 5 of 10 and 2.5 of 10 pN asked for; MTs: mean axial -0.5, 1 and -0.5 pN (3 elements
    # are compressed, 2 MTs)
    assert got == {"prestress_AF_force_fraction": pytest.approx(0.375), "prestress_MT_max_compression_pN": 2.0,
                   "prestress_MT_compressed_count": 2}
    # FA nodes 4, 7, 9: node 7 tied in z, node 9 in x; node 4 free (DOF 15 is node 5's)
    result = SimpleNamespace(constrained_dofs=np.array([3 * 7 + 2, 3 * 9, 15]))
    assert fa_bonded_count(model, result) == 2
