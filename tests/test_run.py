"""A load-case job end to end on a very coarse mesh, and a failing job's outputs."""
import json

import numpy as np
import pandas as pd
import pytest

from endopipe.config import load_config
from endopipe.frame.mesh import write_mesh
from endopipe.fem.newton import SolverError
from endopipe.job.run import run_job
from endopipe.results.collect import collect_summaries
from endopipe.frame.topology import write_topology

from conftest import COARSE


@pytest.fixture(scope="module")
def coarse_sphere(coarse_sphere_frame):
    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(compression=0.2, n_increments=4, prestress_increments=1)
    return cfg, coarse_sphere_frame


def test_continuum_compression_job_writes_every_output(coarse_sphere):
    cfg, d = coarse_sphere
    out = d / "run_no_CSK"
    summary = run_job("suspended", "compression", "no_CSK", cfg, d / "m.npz", d / "t.json", out)
    for name in ("summary.json", "curve.csv", "filaments.csv", "final.vtu", "prestressed.vtu", "solver.log"):
        assert (out / name).exists(), name
    assert not (out / "curve.partial.csv").exists()
    q = summary["quantities"]
    assert q["max_deformation"]["value"] == pytest.approx(0.2)
    assert q["reaction_force_at_max"]["value"] > 0
    # compression squeezes the nucleus: eps3 < 0 < eps1
    assert q["nucleus_min_eps3"]["value"] < 0 < q["nucleus_max_eps1"]["value"]
    curve = pd.read_csv(out / "curve.csv")
    assert len(curve) == q["increments"]["value"]  # one row per converged increment
    assert np.all(np.diff(curve["pseudo_time"]) > 0)
    assert len(pd.read_csv(out / "filaments.csv")) == 0  # no cytoskeleton
    # symmetric compression: equal and opposite plate forces
    main = curve[curve["step"] == "compression"]
    assert np.allclose(main["force_pN"], main["force_bottom_pN"], rtol=1e-6, atol=1e-6)
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "converged" and status["newton_iterations"] == q["newton_iterations"]["value"]
    assert "wall_time_s" not in q  # timings live in status.json, so summary.csv is repeatable
    table = collect_summaries([out / "status.json"], d / "summary.csv")
    assert set(table.columns) == {"model", "case", "variant", "quantity", "value", "unit"}
    assert table.query("quantity == 'force_ratio_to_hybrid'").empty  # no hybrid run to compare with


def test_failed_job_leaves_a_partial_curve_and_no_summary(coarse_sphere):
    cfg, d = coarse_sphere
    bad = json.loads(json.dumps(cfg))
    bad["solver"]["max_iterations"] = 1  # no increment can converge in one iteration
    out = d / "run_fail"
    with pytest.raises(SolverError) as err:
        run_job("suspended", "compression", "no_CSK", bad, d / "m.npz", d / "t.json", out)
    assert "suspended/compression/no_CSK" in str(err.value) and "load fraction" in str(err.value)
    assert not (out / "summary.json").exists()
    failure = json.loads((out / "status.json").read_text())
    assert failure["status"] == "failed" and failure["variant"] == "no_CSK"
    assert (out / "curve.partial.csv").exists()
    assert failure["step"] == "prestress" or failure["step"] == "compression"
    # the last converged state for ParaView, named in the message (tests/test_outputs.py: its content)
    assert (out / "last_converged.vtu").is_file() and str(out / "last_converged.vtu") in str(err.value)


@pytest.fixture(scope="module")
def coarse_slabs(tmp_path_factory):
    d = tmp_path_factory.mktemp("slabs")
    cfg = load_config("config/ci.yaml", {"mesh.size_factor": 3.0})
    for case in (cfg["cases"]["flat"]["shear"], cfg["cases"]["dome"]["shear"]):
        case.update(n_increments=4, prestress_increments=2)
    for model in ("flat", "dome"):
        write_topology(model, cfg, d / f"{model}.json", d / f"{model}.png")
        write_mesh(model, cfg, d / f"{model}.json", d / f"{model}.vtu", d / f"{model}.npz", d / f"{model}_q.json")
    return cfg, d


def test_force_controlled_shear_reproduces_the_displacement_controlled_state(coarse_slabs):
    """Paper 2.4.1 / 3.5: the top nodes' reactions applied as forces give the same state; the
    dome then carries the same total force as a uniform traction on its top face."""
    cfg, d = coarse_slabs
    flat = run_job("flat", "shear", "no_MT", cfg, d / "flat.npz", d / "flat.json", d / "flat_run")
    q = flat["quantities"]
    assert q["max_deformation"]["value"] == pytest.approx(0.15, rel=0.05)  # mean top x displacement / t
    assert q["force_control_relative_difference"]["value"] < 1e-3
    assert q["shear_stress"]["value"] == pytest.approx(q["shear_force_pN"]["value"] / 405.95, rel=1e-3)
    assert q["cytoplasm_max_shear_strain"]["value"] > 0.075  # the top moves 15% of the height
    # no_MT: trusses only in the filament table
    fil = pd.read_csv(d / "flat_run" / "filaments.csv")
    assert len(fil) and "MT" not in set(fil["family"])
    dome = run_job("dome", "shear", "no_MT", cfg, d / "dome.npz", d / "dome.json", d / "dome_run",
                   input_runs={"shear_reference": d / "flat_run" / "summary.json"})
    curve = pd.read_csv(d / "dome_run" / "curve.csv")
    assert curve["force_pN"].iloc[-1] == pytest.approx(q["shear_force_pN"]["value"], rel=1e-9)
    assert dome["quantities"]["shear_force_pN"]["value"] == pytest.approx(q["shear_force_pN"]["value"])


def _flat_compression(d, cfg, variant: str, **case):
    """run_case of the flat compression on the coarse slab, with `case` keys overriding the CI's."""
    from endopipe.job.cases import run_case
    from endopipe.job.model import build_cell_model, load_mesh, load_topology
    from endopipe.job.run import solver_options

    cfg = json.loads(json.dumps(cfg))
    cfg["cases"]["flat"]["compression"].update(n_increments=4, prestress_increments=2, **case)
    model = build_cell_model("flat", cfg, load_mesh(d / "flat.npz"), load_topology(d / "flat.json"), variant)
    options = solver_options(cfg, lambda msg: None, model)
    return model, run_case(model, "compression", cfg, options)


def test_flat_compression_prescribes_the_faces(coarse_slabs):
    """Paper 2.4.1 (`plates: bonded_bottom`): the top plate holds the top face at z = t through
    the prestress, the bottom stays bonded, both faces then travel symmetrically to 50%; the
    plate forces balance and every converged increment is on the curve."""
    cfg, d = coarse_slabs
    t = cfg["geometry"]["flat"]["thickness_um"]
    model, out = _flat_compression(d, cfg, "hybrid", compression=0.5, plates="bonded_bottom")
    top, bottom = model.face_nodes("top"), model.face_nodes("bottom")
    x0 = model.state0.x0_um
    pre, res = out.prestressed.state, out.result.state
    assert np.allclose(pre.x_um[top, 2], t, atol=1e-12) and np.allclose(pre.x_um[bottom], x0[bottom], atol=1e-12)
    assert np.abs(pre.x_um[top, :2] - x0[top, :2]).max() > 1e-3  # the top slides under the AF prestress
    assert np.allclose(res.x_um[top, 2], 0.75 * t, atol=1e-12) and np.allclose(res.x_um[bottom, 2], 0.25 * t, atol=1e-12)
    assert np.allclose(res.x_um[bottom, :2], x0[bottom, :2], atol=1e-12)
    rows = [r for r in out.curve if r["step"] == "compression"]
    assert len(out.curve) == len(out.prestressed.increments) + len(out.result.increments)
    assert rows[-1]["deformation"] == pytest.approx(0.5) and rows[-1]["plate_gap_um"] == pytest.approx(0.5 * t)
    assert np.all(np.diff([r["plate_gap_um"] for r in rows]) < 0)
    force = np.array([r["force_pN"] for r in rows])
    assert force[-1] > 0 and np.all(np.diff(force) > 0)  # the plates press harder as they close
    # equal and opposite plate forces, up to the MT network's pseudo-viscous force (< 1 pN)
    assert np.allclose(force, [r["force_bottom_pN"] for r in rows], rtol=0.0, atol=1.0)
    assert 0.0 <= out.summary["plate_pulling_force_pN"] < force[-1]


def test_flat_compression_by_contact_plates(coarse_slabs):
    """`plates: contact`: the free slab prestressed alone, then unilateral frictionless plates;
    their forces balance, and nodes that pull on a plate (kept by the anti-cycling rule) carry
    little of the force."""
    cfg, d = coarse_slabs
    model, out = _flat_compression(d, cfg, "no_CSK", compression=0.1, plates="contact")
    rows = [r for r in out.curve if r["step"] == "compression"]
    assert rows[-1]["deformation"] == pytest.approx(0.1)
    assert rows[-1]["force_pN"] > 0
    assert rows[-1]["force_pN"] == pytest.approx(rows[-1]["force_bottom_pN"], rel=1e-6)
    top = np.array(sorted(out.result.contact_active["top"]))
    pulling = np.clip(out.result.residual[3 * top + 2], 0.0, None).sum()
    assert top.size and pulling <= 0.02 * rows[-1]["force_pN"]


def test_flat_compression_with_sliding_faces(coarse_slabs):
    """`plates: sliding`: both faces held in z only; the slab expands in plane, and the
    determinate in-plane supports carry nothing (nothing else pushes in plane)."""
    from endopipe.job.cases.slab_compression import slab_in_plane_supports

    cfg, d = coarse_slabs
    t = cfg["geometry"]["flat"]["thickness_um"]
    model, out = _flat_compression(d, cfg, "no_CSK", compression=0.3, plates="sliding")
    bottom = model.face_nodes("bottom")
    res = out.result
    assert np.allclose(res.state.x_um[bottom, 2], 0.15 * t, atol=1e-12)
    assert np.abs(res.state.u_um[bottom, :2]).max() > 1e-3  # the bottom slides outwards
    force = out.curve[-1]["force_pN"]
    assert force > 0 and force == pytest.approx(out.curve[-1]["force_bottom_pN"], rel=1e-9)
    supports = np.concatenate([np.asarray(bc.dofs) for bc in slab_in_plane_supports(model, with_z=False)])
    assert np.abs(res.residual[supports]).max() <= 1e-6 * force


def test_pipette_tension_protocol(coarse_sphere):
    """Paper 2.2.2: bond by pressing, pull back until the force turns tensile (L0 at zero force,
    interpolated), then stretch to 50% of L0; the force is tensile and grows along the stretch."""
    cfg, d = coarse_sphere
    cfg = json.loads(json.dumps(cfg))
    cfg["cases"]["suspended"]["tension"].update(n_increments=4, prestress_increments=1, bond_increments=4,
                                                pullback_increments=2)
    out = d / "run_tension"
    q = run_job("suspended", "tension", "no_CSK", cfg, d / "m.npz", d / "t.json", out)["quantities"]
    curve = pd.read_csv(out / "curve.csv")
    assert list(dict.fromkeys(curve["step"])) == ["prestress", "bond", "pull_back", "stretch"]
    l0 = q["reference_length_L0_um"]["value"]
    bonded_gap = 7.4 * (1 - cfg["cases"]["suspended"]["tension"]["bond_compression"])
    pulled = curve[curve["step"] == "pull_back"]
    assert bonded_gap < l0 <= pulled["plate_gap_um"].max()
    assert pulled["force_pN"].iloc[0] < 0 < pulled["force_pN"].iloc[-1]  # pressing, then pulling
    stretch = curve[curve["step"] == "stretch"]
    assert stretch["deformation_1"].iloc[-1] == pytest.approx(0.5)
    assert np.all(np.diff(stretch["force_pN"]) > 0) and q["reaction_force_at_max"]["value"] > 0
    area = np.pi * 3.7**2
    assert q["secant_modulus"]["value"] == pytest.approx(q["reaction_force_at_max"]["value"] / area / 0.5, rel=1e-9)


def test_adherent_compression_balances_the_base(tmp_path_factory):
    """Base fixed, a plate on top: the plate force is carried by the base's reactions."""
    from endopipe.job.cases import run_case
    from endopipe.job.model import build_cell_model, load_mesh, load_topology
    from endopipe.job.run import solver_options

    from conftest import write_frame

    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["adherent"]["compression"].update(compression=0.2, n_increments=4, prestress_increments=1)
    d = write_frame("adherent", cfg, tmp_path_factory.mktemp("adherent"))
    model = build_cell_model("adherent", cfg, load_mesh(d / "m.npz"), load_topology(d / "t.json"), "no_CSK")
    out = run_case(model, "compression", cfg, solver_options(cfg, lambda msg: None, model))
    rows = [r for r in out.curve if r["step"] == "compression"]
    assert rows[-1]["deformation"] == pytest.approx(0.2)
    force = rows[-1]["force_pN"]
    base = model.face_nodes("base")
    assert force > 0 and float(out.result.residual[3 * base + 2].sum()) == pytest.approx(force, rel=1e-6)


def test_a_cases_own_solver_settings_reach_its_jobs_alone(coarse_sphere):
    """cases.<model>.<case>.solver is merged over the solver section for that case's jobs: a
    section no increment can converge with (one Newton iteration) fails the compression unless
    the compression's own settings lift it; the tension's own settings do not."""
    cfg, d = coarse_sphere
    bad = json.loads(json.dumps(cfg))
    bad["solver"]["max_iterations"] = 1
    bad["cases"]["suspended"]["tension"]["solver"] = {"max_iterations": 30}
    with pytest.raises(SolverError):
        run_job("suspended", "compression", "no_CSK", bad, d / "m.npz", d / "t.json", d / "run_other_case")
    bad["cases"]["suspended"]["compression"]["solver"] = {"max_iterations": 30}
    summary = run_job("suspended", "compression", "no_CSK", bad, d / "m.npz", d / "t.json", d / "run_own_case")
    assert summary["quantities"]["max_deformation"]["value"] == pytest.approx(0.2)


def test_status_carries_the_cost_profile(coarse_sphere):
    """status.json and run_status.csv: increments, iterations, passes, cut-backs, factorisations
    and the seconds in each part, consistent with the curve and the wall time."""
    cfg, d = coarse_sphere
    out = d / "run_cost"
    summary = run_job("suspended", "compression", "no_CSK", cfg, d / "m.npz", d / "t.json", out)
    cost = json.loads((out / "status.json").read_text())["cost"]
    q = summary["quantities"]
    assert cost["increments"] == q["increments"]["value"] and cost["newton_iterations"] == q["newton_iterations"]["value"]
    # one factorisation per Newton iteration with the direct solver (pardiso-single: none factorised
    # again in double precision on this well-conditioned model), one pass at least per increment
    assert cost["double_fallbacks"] == 0
    assert cost["factorisations"] == cost["newton_iterations"] and cost["active_set_passes"] >= cost["increments"]
    wall = json.loads((out / "status.json").read_text())["wall_time_s"]
    assert 0 < cost["assembly_s"] and 0 < cost["linear_solve_s"] and cost["other_s"] > 0
    assert cost["assembly_s"] + cost["linear_solve_s"] + cost["other_s"] == pytest.approx(wall)
    collect_summaries([out / "status.json"], d / "cost_summary.csv", d / "cost_status.csv")
    table = pd.read_csv(d / "cost_status.csv")
    assert table["factorisations"].iloc[0] == cost["factorisations"] and table["cutbacks"].iloc[0] == cost["cutbacks"]
    assert table["double_fallbacks"].iloc[0] == 0
