"""The monolayer: lattice, periodic tiling, junctions, loads and closed forms.

Meshes are the 7-cell flat monolayer at coarse sizes (linear tetrahedra where a test needs no
more), built once per module.
"""
import copy

import numpy as np
import pytest

from endopipe.config import ConfigError, load_config
from endopipe.frame.monolayer import (MonolayerError, cell_centres_um, elongation_matrix, hrz_face_weights_um2,
                                      lattice_cells, tile_monolayer)
from endopipe.frame.monolayer_frame import build_monolayer_mesh, monolayer_topology

EDGE = 12.5


@pytest.fixture(scope="module")
def base_cfg(request):
    from pathlib import Path

    cfg = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")
    cfg["mesh"]["size_factor"] = 4.0
    cfg["mesh"]["order"] = 1
    cfg["models"] = ["monolayer"]
    cfg["geometry"]["monolayer"]["boundary"] = "free_patch"  # the periodic cell: tests/test_periodic_cell.py
    return cfg


def frame(cfg):
    topo = monolayer_topology(cfg)
    mesh, _ = build_monolayer_mesh(cfg, topo)
    return mesh, topo


@pytest.fixture(scope="module")
def tied_frame(base_cfg):
    return frame(base_cfg)


@pytest.fixture(scope="module")
def springs_frame(base_cfg):
    cfg = copy.deepcopy(base_cfg)
    cfg["geometry"]["monolayer"]["junction"] = "springs"
    return frame(cfg)


# ---------------------------------------------------------------------------- lattice
def test_rings_give_7_and_19_cells_centre_first_neighbours_a_cell_width_apart():
    assert len(lattice_cells(1)) == 7 and len(lattice_cells(2)) == 19
    c = cell_centres_um(1, EDGE)
    assert np.allclose(c[0], 0.0)
    assert np.allclose(np.linalg.norm(c[1:], axis=1), np.sqrt(3.0) * EDGE)
    with pytest.raises(ValueError, match="rings"):
        lattice_cells(0)


def test_elongation_keeps_area_and_volume():
    m = elongation_matrix(2.0)
    assert np.linalg.det(m) == pytest.approx(1.0)
    assert m[0, 0] / m[1, 1] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="elongation"):
        elongation_matrix(0.0)


def test_hrz_shares_are_positive_and_add_up_to_the_area():
    p = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0], [1, 0, 0], [1, 0.5, 0], [0, 0.5, 0]], float)
    w = hrz_face_weights_um2(p, np.array([[0, 1, 2, 3, 4, 5]]))
    assert np.all(w > 0) and w.sum() == pytest.approx(1.0)


# ---------------------------------------------------------------------------- tiling
def test_tied_monolayer_shares_the_junction_nodes_and_keeps_the_anchors(tied_frame, springs_frame):
    mesh, topo = tied_frame
    assert len(mesh["junction_cells"]) == 12  # 6 spokes and 6 ring edges
    assert np.array_equal(mesh["junction_node_a"], mesh["junction_node_b"])
    # every junction carries the full face, edge x thickness
    for e in range(12):
        assert mesh["junction_weight_um2"][mesh["junction_edge"] == e].sum() == pytest.approx(EDGE * 0.5)
    coords = np.asarray(topo["nodes"]["coordinates_um"])
    an = mesh["anchor_nodes"]
    assert np.abs(mesh["points_um"][an[an >= 0]] - coords[an >= 0]).max() < 1e-9
    springs, _ = springs_frame
    n_pairs = len(mesh["junction_node_a"])
    assert len(springs["points_um"]) > len(mesh["points_um"])
    gap = springs["points_um"][springs["junction_node_a"]] - springs["points_um"][springs["junction_node_b"]]
    assert len(springs["junction_node_a"]) == n_pairs and np.abs(gap).max() < 1e-9


def test_a_mesh_without_periodic_sides_is_refused_naming_the_faces(base_cfg):
    from endopipe.frame.mesh import build_mesh

    unit = build_mesh("flat", base_cfg, None, periodic_sides=False).npz_arrays()
    with pytest.raises(MonolayerError, match="side .* do not match node for node"):
        tile_monolayer(unit, 1, EDGE, 1.0, "tied")


# ---------------------------------------------------------------------------- solves
def _model(cfg, mesh, topo, variant):
    from endopipe.job.model import build_cell_model

    return build_cell_model("monolayer", cfg, mesh, topo, variant)


def _options():
    from endopipe.fem.newton import SolverOptions

    return SolverOptions(rtol=1e-10, utol=1e-12, max_iterations=30, linear_solver="superlu")


def test_knockouts_remove_their_family_from_every_cell(base_cfg, tied_frame):
    mesh, topo = tied_frame
    hybrid = _model(base_cfg, mesh, topo, "hybrid")
    no_af = _model(base_cfg, mesh, topo, "no_AF")
    n_af_unit = len(topo["unit"]["families"]["AF"]["elements"])
    assert len(hybrid.families["AF"].conn) == 7 * n_af_unit
    assert np.array_equal(np.bincount(hybrid.element_cell["AF"]), np.full(7, n_af_unit))
    assert "AF" not in no_af.families and "MT" in no_af.families
    assert set(_model(base_cfg, mesh, topo, "no_CSK").families) == set()
    # a tied junction node's reaction is split equally between the cells that share it
    from endopipe.job.cases.monolayer import _cell_node_shares

    share = _cell_node_shares(hybrid)
    assert np.allclose(share.sum(axis=0), 1.0)
    junction_nodes = np.unique(mesh["junction_node_a"])
    assert set(np.round(share[:, junction_nodes].max(axis=0), 12)) <= {0.5, round(1 / 3, 12)}


def _affine_solve(cfg, mesh, topo, eps=0.05):
    """7 homogeneous continuum cells (nucleus = cytoplasm, a vanishing membrane), bottom bonded
    to a substrate stretched by eps in x and y, the patch's outer sides following it in x and y:
    the exact solution is the homogeneous u = (eps X, eps Y, (lambda_z - 1) Z)."""
    from endopipe.fem.newton import solve
    from endopipe.fem.steps import Dirichlet, LoadStep

    cfg = copy.deepcopy(cfg)
    cfg["materials"]["nucleus"].update(cfg["materials"]["cytoplasm"])
    cfg["materials"]["membrane"]["shear_modulus_Pa"] = 1e-9
    model = _model(cfg, mesh, topo, "no_CSK")
    x0 = model.state0.x0_um
    bottom, side = model.face_nodes("bottom"), model.face_nodes("side")
    side = np.setdiff1d(side, bottom)
    u_b = np.column_stack([eps * x0[bottom, 0], eps * x0[bottom, 1], np.zeros(len(bottom))])
    dofs_s = np.concatenate([3 * side, 3 * side + 1])
    u_s = np.concatenate([eps * x0[side, 0], eps * x0[side, 1]])
    step = LoadStep("stretch", dirichlet=[Dirichlet(model.dofmap.translation_dofs(bottom).ravel(), u_b.ravel()),
                                          Dirichlet(dofs_s, u_s)], n_increments=1)
    res = solve(model.element_sets, model.dofmap, model.state0, [step], _options())
    return model, res, cfg


def _lambda_z(cfg, eps):
    """sigma_zz = 0 of the compressible neo-Hookean under F = diag(1 + eps, 1 + eps, lambda_z)."""
    from scipy.optimize import brentq

    from endopipe.fem.materials import NeoHookean

    mat = NeoHookean(cfg["materials"]["cytoplasm"]["shear_modulus_Pa"], cfg["materials"]["cytoplasm"]["bulk_modulus_Pa"])
    lam = 1.0 + eps

    def p_zz(lz):
        return mat.first_piola(np.diag([lam, lam, lz])[None])[0, 2, 2]

    return brentq(p_zz, 0.5, 1.5, xtol=1e-14)


def test_tied_cells_stretched_on_their_substrate_deform_as_one_homogeneous_block(base_cfg, tied_frame):
    mesh, topo = tied_frame
    eps = 0.05
    model, res, cfg = _affine_solve(base_cfg, mesh, topo, eps)
    x0 = model.state0.x0_um
    exact = np.column_stack([eps * x0[:, 0], eps * x0[:, 1], (_lambda_z(cfg, eps) - 1.0) * x0[:, 2]])
    assert np.abs(res.state.u_um - exact).max() < 1e-7 * eps * 25.0


def test_dropping_the_junctions_breaks_the_homogeneous_field(base_cfg, springs_frame):
    """The same load with springs of negligible stiffness: the cells' shared faces are free, so
    the field is no longer the block's (this is what a dropped junction does)."""
    mesh, topo = springs_frame
    cfg = copy.deepcopy(base_cfg)
    cfg["materials"]["junction"]["normal_stiffness_Pa_per_um"] = 1e-6
    eps = 0.05
    model, res, cfg = _affine_solve(cfg, mesh, topo, eps)
    x0 = model.state0.x0_um
    exact = np.column_stack([eps * x0[:, 0], eps * x0[:, 1], (_lambda_z(cfg, eps) - 1.0) * x0[:, 2]])
    assert np.abs(res.state.u_um - exact).max() > 1e-3 * eps * 25.0


def _shear(cfg, mesh, topo, variant, substrate="bonded"):
    from endopipe.job.cases.monolayer import run_shear_and_stretch

    model = _model(cfg, mesh, topo, variant)
    cfg = copy.deepcopy(cfg)
    cfg["cases"]["monolayer"]["shear"].update(prestress_increments=1, n_increments=1, substrate=substrate)
    return model, run_shear_and_stretch(model, cfg, _options(), None, "shear", 1.0, 0.0, 0.0)


def test_wall_shear_is_carried_by_the_substrate_and_junction_springs_balance(base_cfg, springs_frame):
    from endopipe.job.cases.monolayer import _cell_internal_forces, junction_forces_pN

    mesh, topo = springs_frame
    cfg = copy.deepcopy(base_cfg)
    cfg["materials"]["junction"]["normal_stiffness_Pa_per_um"] = 100.0
    model, outcome = _shear(cfg, mesh, topo, "no_CSK")
    s = outcome.summary
    # the applied force is tau x the apical area, and the substrate takes all of it
    assert s["applied_shear_force_pN"] == pytest.approx(1.0 * s["apical_area_um2"], rel=1e-12)
    assert -s["substrate_shear_force_pN"] == pytest.approx(s["applied_shear_force_pN"], rel=1e-8)
    assert s["apical_area_um2"] == pytest.approx(7 * 1.5 * np.sqrt(3) * EDGE**2, rel=1e-9)
    # the spring force on each cell-a node is what cell a's elements take there: both sides balance
    f_spring = junction_forces_pN(model, outcome.result)
    f_cells = _cell_internal_forces(model, outcome.result)
    node_a = mesh["junction_node_a"]
    cells = mesh["junction_cells"][mesh["junction_edge"]]
    top_or_bottom = np.isin(node_a, np.concatenate([model.face_nodes("top"), model.face_nodes("bottom")]))
    node_b = mesh["junction_node_b"]
    springs_at = np.bincount(np.concatenate([node_a, node_b]), minlength=model.n_mesh_nodes)
    single = ~top_or_bottom & (springs_at[node_a] == 1) & (springs_at[node_b] == 1)
    assert single.sum() > 10
    scale = np.abs(f_spring).max()
    assert np.abs(f_cells[cells[single, 0], node_a[single]] - f_spring[single]).max() < 1e-6 * scale
    assert np.abs(f_cells[cells[single, 1], node_b[single]] + f_spring[single]).max() < 1e-6 * scale
    table = outcome.tables["junctions"]
    assert len(table) == 12 and np.all(np.isfinite(table["normal_traction_mean_Pa"]))


def test_bad_monolayer_input_is_refused_before_any_work(base_cfg):
    from endopipe.config import validate_config

    def refused(edit, match):
        cfg = copy.deepcopy(base_cfg)
        edit(cfg)
        with pytest.raises(ConfigError, match=match):
            validate_config(cfg)

    refused(lambda c: c["geometry"]["monolayer"].update(rings=0), "geometry.monolayer.rings")
    refused(lambda c: c["geometry"]["monolayer"].update(elongation=0), "geometry.monolayer.elongation")
    refused(lambda c: c["geometry"]["monolayer"].update(junction="glued"), "geometry.monolayer.junction")
    refused(lambda c: c["geometry"]["monolayer"].update(junction="springs"), "materials.junction.normal_stiffness")
    refused(lambda c: c["cases"]["flat"].update(shear_stretch={"enabled": True}), "cases.flat")


def test_the_monolayer_pictures_draw_from_a_run(base_cfg, tied_frame, tmp_path):
    import pandas as pd

    from endopipe.results.pictures.monolayer import cell_outlines_um, render_cells, render_junctions

    mesh, topo = tied_frame
    model, outcome = _shear(base_cfg, mesh, topo, "no_CSK")
    cells = outcome.tables["cells"]
    assert cells["substrate_force_x_pN"].sum() == pytest.approx(outcome.summary["substrate_shear_force_pN"], rel=1e-9)
    outlines = cell_outlines_um(mesh | {"elongation": np.array(1.0)}, EDGE)
    # the outlines' corners are the mesh's corners: every outline corner is a mesh node
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(mesh["points_um"][:, :2]).query(outlines.reshape(-1, 2))
    assert dist.max() < 1e-9
    render_cells(mesh, outcome.tables["cells"], EDGE, tmp_path / "cells.png")
    render_junctions(mesh, pd.DataFrame(outcome.tables["junctions"]), EDGE, tmp_path / "junctions.png")
    assert (tmp_path / "cells.png").stat().st_size > 1000 and (tmp_path / "junctions.png").stat().st_size > 1000


def test_elongation_verdict_reads_the_centre_cell_change():
    import pandas as pd

    from endopipe.results.monolayer_claims import elongation_change

    def study(eps_regular, eps_elongated):
        return pd.DataFrame([
            {"point": p, "model": "monolayer", "case": "shear", "variant": "no_CSK",
             "quantity": "centre_cell_nucleus_max_eps1", "value": v}
            for p, v in (("elongation_1", eps_regular), ("elongation_2", eps_elongated))])

    assert elongation_change(study(0.010, 0.011))["ours"] == pytest.approx(0.1)
    assert elongation_change(study(0.010, 0.007))["ours"] == pytest.approx(0.3)
    assert np.isnan(elongation_change(None)["ours"])


def test_bonded_at_the_fas_only_holds_the_bottom_fas_and_lets_the_rest_slide(base_cfg, tied_frame):
    from endopipe.job import post

    mesh, topo = tied_frame
    model, outcome = _shear(base_cfg, mesh, topo, "no_CSK", substrate="fa_only")  # the FA nodes are mesh nodes
    bottom = model.face_nodes("bottom")
    fa_bottom = np.intersect1d(post.fa_nodes(model), bottom)
    # 7 hexagons have 24 distinct bottom corners when neighbours share theirs (tied)
    assert len(fa_bottom) == 24
    u = outcome.result.state.u_um
    assert np.abs(u[fa_bottom]).max() == 0.0 and np.abs(u[bottom, 2]).max() == 0.0
    others = np.setdiff1d(bottom, fa_bottom)
    assert np.abs(u[others, :2]).max() > 1e-6  # the rest of the bottom slides
    # the applied shear is taken by the FAs alone (the sliding nodes carry no x reaction)
    r = outcome.result.residual
    assert -r[3 * fa_bottom].sum() == pytest.approx(outcome.summary["applied_shear_force_pN"], rel=1e-6)
