"""The periodic cell (geometry.monolayer.boundary: periodic): one cell tied to its images stands
for the infinite layer.  Meshes are the flat cell at a coarse size, linear tetrahedra, built
once per module."""
import copy
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from endopipe.config import load_config
from endopipe.fem.periodic import FacePair, PeriodicConstraints, PeriodicMeshError
from endopipe.frame.monolayer import MONOLAYER_FACE_IDS, MonolayerError, lattice_vectors_um, periodic_unit
from endopipe.frame.monolayer_frame import build_monolayer_mesh, monolayer_topology

EDGE = 12.5


@pytest.fixture(scope="module")
def base_cfg():
    cfg = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")
    cfg["mesh"]["size_factor"] = 4.0
    cfg["mesh"]["order"] = 1
    cfg["models"] = ["monolayer"]
    return cfg


def frame(cfg, **monolayer):
    cfg = copy.deepcopy(cfg)
    cfg["geometry"]["monolayer"].update(monolayer)
    topo = monolayer_topology(cfg)
    mesh, _ = build_monolayer_mesh(cfg, topo)
    return cfg, mesh, topo


@pytest.fixture(scope="module")
def periodic_frame(base_cfg):
    return frame(base_cfg, boundary="periodic")


@pytest.fixture(scope="module")
def patch_frame(base_cfg):
    return frame(base_cfg, boundary="free_patch", rings=1)


def _model(cfg, mesh, topo, variant):
    from endopipe.job.model import build_cell_model

    return build_cell_model("monolayer", cfg, mesh, topo, variant)


def _options():
    from endopipe.fem.newton import SolverOptions

    return SolverOptions(rtol=1e-12, utol=1e-12, etol=1e-16, max_iterations=40, linear_solver="superlu")


def _run(cfg, model, tau_Pa=1.0, stretch=0.0):
    from endopipe.job.cases.monolayer import run_shear_and_stretch

    cfg = copy.deepcopy(cfg)
    cfg["cases"]["monolayer"]["shear"].update(prestress_increments=1, n_increments=1)
    return run_shear_and_stretch(model, cfg, _options(), None, "shear", tau_Pa, stretch, stretch)


# ---------------------------------------------------------------------------- the frame
def test_the_periodic_cell_pairs_each_side_with_its_opposite_one_lattice_vector_away(periodic_frame):
    cfg, mesh, topo = periodic_frame
    x = mesh["points_um"]
    lattice = lattice_vectors_um(EDGE)
    for k in range(3):
        rows = mesh["periodic_pair"] == k
        gap = x[mesh["periodic_slave_nodes"][rows]] - x[mesh["periodic_master_nodes"][rows]] - lattice[k]
        assert rows.sum() > 10 and np.abs(gap).max() < 1e-9
    assert len(topo["nodes"]["coordinates_um"]) == len(topo["unit"]["nodes"]["coordinates_um"])
    # every lateral face is a junction with the image
    assert MONOLAYER_FACE_IDS["side"] not in set(mesh["surface_tri_face"].tolist())


@pytest.mark.parametrize("shape, elongation", [("dome", 1.0), ("flat", 2.0)])
def test_the_dome_and_the_elongated_cell_are_periodic_too(base_cfg, shape, elongation):
    cfg, mesh, topo = frame(base_cfg, boundary="periodic", cell_shape=shape, elongation=elongation)
    x = mesh["points_um"]
    lattice = lattice_vectors_um(EDGE, elongation)
    gap = x[mesh["periodic_slave_nodes"]] - x[mesh["periodic_master_nodes"]] - lattice[mesh["periodic_pair"]]
    assert np.abs(gap).max() < 1e-9
    model = _model(cfg, mesh, topo, "hybrid")
    assert model.constraints.slave_nodes.size > 30


def test_lateral_fas_come_in_whole_periodic_classes(base_cfg, periodic_frame):
    """The flat cell's FAs at the hexagon's corners lie on the lateral faces.  The six corners
    fall into two periodic classes of three.  Each class is one point of the infinite layer,
    where three cells meet, and all three corners of a class carry an FA.  The constraints
    therefore make each class one node holding the FAs of three cells, which is what the tied
    patch does when it merges a vertex."""
    cfg, mesh, topo = periodic_frame
    model = _model(cfg, mesh, topo, "hybrid")
    from endopipe.job import post

    fa = post.fa_nodes(model)
    pc = model.constraints
    master_of = np.arange(model.dofmap.n_nodes)
    master_of[pc.slave_nodes] = pc.master_nodes
    on_lateral = fa[np.isin(fa, np.concatenate([pc.slave_nodes, pc.master_nodes]))]
    assert on_lateral.size == 12  # the 6 corners, bottom and top
    for m in np.unique(master_of[on_lateral]):
        members = np.flatnonzero(master_of == m)
        assert members.size == 3 and np.isin(members, fa).all()


def test_a_mesh_that_is_not_periodic_is_refused_naming_the_sides(base_cfg):
    from endopipe.frame.mesh import build_mesh

    cfg = copy.deepcopy(base_cfg)
    topo = monolayer_topology(cfg)
    unit_topo = topo["unit"]
    xyz = np.asarray(unit_topo["nodes"]["coordinates_um"], float)
    from endopipe.frame.mesh import MESH_NODE_KINDS

    mask = np.isin(np.array(unit_topo["nodes"]["kind"], dtype=object), MESH_NODE_KINDS)
    plain = build_mesh("flat", cfg, xyz[mask], periodic_sides=False).npz_arrays()
    with pytest.raises(MonolayerError, match=r"side [0-2] / side [3-5].*not periodic"):
        periodic_unit(plain, EDGE, 1.0, "tied")


def test_a_lattice_vector_that_does_not_match_the_mesh_is_refused_naming_the_sides(periodic_frame):
    cfg, mesh, topo = periodic_frame
    broken = dict(mesh)
    broken["periodic_lattice_um"] = mesh["periodic_lattice_um"] * np.array([[1.0], [1.01], [1.0]])
    with pytest.raises(PeriodicMeshError, match=r"side 1 / side 4"):
        _model(cfg, broken, topo, "no_CSK")


# ---------------------------------------------------------------------------- solves
def test_the_substrate_carries_the_wall_shear_of_the_cells_apical_area(periodic_frame):
    cfg, mesh, topo = periodic_frame
    outcome = _run(cfg, _model(cfg, mesh, topo, "no_CSK"))
    s = outcome.summary
    assert s["apical_area_um2"] == pytest.approx(1.5 * np.sqrt(3) * EDGE**2, rel=1e-9)
    assert -s["substrate_shear_force_pN"] == pytest.approx(s["applied_shear_force_pN"], rel=1e-8)
    assert len(outcome.tables["junctions"]) == 3 and len(outcome.tables["cells"]) == 1


def _supercell_pairs(x, candidates, lattice):
    """Face pairs of the 7-cell patch's outer lateral faces under the 7-cell supercell's
    translations, (2, 1), (-1, 3), (-3, 2) in lattice steps (each of length sqrt 7 cells)."""
    tree = cKDTree(x[candidates])
    pairs = []
    for name, (i, j) in {"S0": (2, 1), "S1": (-1, 3), "S2": (-3, 2)}.items():
        vector = i * lattice[0] + j * lattice[1]
        dist, match = tree.query(x[candidates] - vector)
        hit = dist < 1e-9
        pairs.append(FacePair(name, candidates[hit], candidates[match[hit]], vector))
    paired = np.unique(np.concatenate([np.concatenate([p.slave_nodes, p.master_nodes]) for p in pairs]))
    assert np.array_equal(paired, np.unique(candidates))  # every outer node has an image
    return pairs


@pytest.mark.parametrize("variant", ["no_CSK", "hybrid", "no_MT", "no_AF"])
def test_seven_tied_cells_with_periodic_outer_faces_are_the_periodic_cell(variant, periodic_frame, patch_frame):
    """The 7-cell patch made periodic on its outer faces (the 7-cell supercell tiles the plane)
    under the same wall shear stress and substrate stretch: its centre cell's field is the
    periodic cell's, node for node, to the solver's tolerance."""
    cfg_p, mesh_p, topo_p = periodic_frame
    cfg_s, mesh_s, topo_s = patch_frame
    periodic = _model(cfg_p, mesh_p, topo_p, variant)
    patch = _model(cfg_s, mesh_s, topo_s, variant)
    outer = np.unique(patch.face_tris("side"))
    pins = [] if patch.constraints is None else patch.constraints.pairs
    patch.constraints = PeriodicConstraints(patch.state0.x0_um, pins + _supercell_pairs(
        patch.state0.x0_um, outer, lattice_vectors_um(EDGE)))
    patch.mesh = {**patch.mesh, "boundary": np.array("periodic")}  # the supercell: periodic too
    one = _run(cfg_p, periodic, tau_Pa=1.0, stretch=0.03)
    seven = _run(cfg_s, patch, tau_Pa=1.0, stretch=0.03)
    x_one = mesh_p["points_um"]
    dist, at = cKDTree(mesh_s["points_um"]).query(x_one)
    assert dist.max() < 1e-9  # the centre cell's nodes
    u_one = one.result.state.u_um[: len(x_one)]
    u_seven = seven.result.state.u_um[at]
    scale = np.abs(u_one).max()
    assert scale > 0.1
    np.testing.assert_allclose(u_seven, u_one, atol=1e-6 * scale)
    eps_one = one.tables["cells"].iloc[0]["nucleus_max_eps1"]
    assert seven.tables["cells"]["nucleus_max_eps1"].to_numpy() == pytest.approx(eps_one, rel=1e-5)


def test_without_the_outer_constraints_the_patch_centre_is_not_the_periodic_cell(periodic_frame, patch_frame):
    """The same comparison with the patch's outer faces free: the border reaches the centre."""
    cfg_p, mesh_p, topo_p = periodic_frame
    cfg_s, mesh_s, topo_s = patch_frame
    one = _run(cfg_p, _model(cfg_p, mesh_p, topo_p, "no_CSK"), stretch=0.03)
    seven = _run(cfg_s, _model(cfg_s, mesh_s, topo_s, "no_CSK"), stretch=0.03)
    dist, at = cKDTree(mesh_s["points_um"]).query(mesh_p["points_um"])
    u_one = one.result.state.u_um[: len(mesh_p["points_um"])]
    assert np.abs(seven.result.state.u_um[at] - u_one).max() > 1e-3 * np.abs(u_one).max()


def test_periodic_springs_across_the_seam_balance_and_follow_the_stretch(base_cfg):
    """Springs between each node and its image: with a stiff junction the cell is the tied
    periodic cell; the seam offset (F - I) a keeps a stretched substrate from opening them."""
    from endopipe.job.cases.monolayer import junction_forces_pN

    cfg = copy.deepcopy(base_cfg)
    cfg["materials"]["junction"]["normal_stiffness_Pa_per_um"] = 1e9
    cfg_t, mesh_t, topo_t = frame(cfg, boundary="periodic", junction="tied")
    cfg_s, mesh_s, topo_s = frame(cfg, boundary="periodic", junction="springs")
    tied = _run(cfg_t, _model(cfg_t, mesh_t, topo_t, "no_CSK"), stretch=0.05)
    model = _model(cfg_s, mesh_s, topo_s, "no_CSK")
    assert model.constraints is None and any(es.name == "junction" for es in model.element_sets)
    springs = _run(cfg_s, model, stretch=0.05)
    u_t, u_s = tied.result.state.u_um, springs.result.state.u_um
    assert np.abs(u_s - u_t).max() < 1e-4 * np.abs(u_t).max()  # the gap falls as 1/k: 6.6e-4 um at 1e7 Pa/um
    f = junction_forces_pN(model, springs.result)
    assert np.abs(f).max() > 0.1
    t_tied = tied.tables["junctions"]["normal_traction_mean_Pa"].to_numpy()
    t_springs = springs.tables["junctions"]["normal_traction_mean_Pa"].to_numpy()
    np.testing.assert_allclose(t_springs, t_tied, rtol=0.05, atol=0.05 * np.abs(t_tied).max())


# ---------------------------------------------------------------------------- the comparison
def test_the_comparison_counts_the_rings_whose_centre_is_within_5pct_and_stays_so():
    import pandas as pd

    from endopipe.results.periodic_comparison import boundary_comparison

    def rows(point, model, case, values):
        return [{"point": point, "model": model, "case": case, "variant": "hybrid", "quantity": q, "value": v}
                for q, v in values.items()]

    q = "centre_cell_nucleus_max_eps1"
    study = pd.DataFrame(
        rows("periodic", "monolayer", "shear", {q: 1.00, "centre_cell_junction_normal_traction_peak_Pa": 10.0})
        + rows("patch_7", "monolayer", "shear", {q: 1.04, "centre_cell_junction_normal_traction_peak_Pa": 13.0})
        + rows("patch_19", "monolayer", "shear", {q: 1.06, "centre_cell_junction_normal_traction_peak_Pa": 10.4})
        + rows("periodic", "flat", "wall_shear", {"nucleus_max_eps1": 3.0}))
    table = boundary_comparison(study).set_index("quantity")
    eps = table.loc["nucleus eps1, peak"]
    assert eps["isolated_vs_periodic"] == pytest.approx(2.0)
    assert eps["rings_within_5pct"] == "> 2"  # 7 cells within, 19 not: not yet settled
    traction = table.loc["centre cell's junctions: normal traction, peak (Pa)"]
    assert traction["rings_within_5pct"] == "2" and np.isnan(traction["isolated"])
