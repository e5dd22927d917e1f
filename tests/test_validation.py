"""The reproduction check (endopipe.results.validation), the studies (endopipe.config.studies, study_results)
and the report on a synthetic results tree (no solver needed)."""
import json

import numpy as np
import pandas as pd
import pytest

from endopipe.config import validate_config
from endopipe.results.report import build_report
from endopipe.config.studies import expand_studies, point_name
from endopipe.results.study_results import point_changes
from endopipe.config.targets import paper_targets
from endopipe.results.validation import AGREES, DIFFERS, NOT_COMPUTED, check, stiffening_ratio, validate

QUANTITY = {"shear_force": "shear_force_pN", "reference_area": "reference_area_um2"}


def test_stiffening_ratio_of_known_curves():
    d = np.linspace(0.0, 0.5, 21)
    assert stiffening_ratio(d, 3.0 * d) == pytest.approx(1.0)
    # F = d^2: slopes (d1^2 - (0.75 d1)^2) / (d1/4) over (d1/4)^2 / (d1/4) = 7
    assert stiffening_ratio(d, d**2) == pytest.approx(7.0, rel=1e-9)
    assert stiffening_ratio(d, np.sqrt(d)) < 1.0


def _write_tree(tmp_path, scale=1.0, failed=()):
    """A results tree whose summary holds every paper target's value (x scale) and curves."""
    rows, status = [], []
    runs = tmp_path / "runs"
    for t in paper_targets():
        if t["model"] == "all" or not t["value"] or t["id"] == "tens_modulus_exp":  # one secant modulus
            continue
        q = QUANTITY.get(t["quantity"], t["quantity"])
        rows.append((t["model"], t["case"], t["variant"], q, float(t["value"]) * scale, t["unit"]))
    rows.append(("flat", "shear", "hybrid", "force_control_relative_difference", 1e-5, "1"))
    keys = {(m, c, v) for m, c, v, *_ in rows} | {(m, c, "hybrid") for m, c, v, *_ in rows}
    for m, c, v in sorted(keys):
        ok = (m, c, v) not in failed
        rows.append((m, c, v, "converged", 1.0 if ok else 0.0, "1"))
        status.append({"model": m, "case": c, "variant": v, "status": "converged" if ok else "failed",
                       "wall_time_s": 1.0, "newton_iterations": 5, "n_dofs": 10, "step": "" if ok else "compression",
                       "load_fraction": "" if ok else 0.4, "message": "" if ok else "did not converge at 0.4"})
        d = np.linspace(0.0, 0.5, 11)
        run = runs / m / c / v
        run.mkdir(parents=True, exist_ok=True)
        stiff = 5.0 if m == "flat" else 1.0
        curve = pd.DataFrame({"step": "compression" if c == "compression" else ("stretch" if c == "tension" else "shear"),
                              "deformation_1": d, "force_pN": stiff * 1e3 * (d + d**2)})
        if c == "compression" and m == "suspended":
            curve["force_bottom_pN"] = curve["force_pN"]
        if ok:
            curve.to_csv(run / "curve.csv", index=False)
            pd.DataFrame(columns=["family"]).to_csv(run / "filaments.csv", index=False)
    pd.DataFrame(rows, columns=["model", "case", "variant", "quantity", "value", "unit"]).to_csv(
        tmp_path / "summary.csv", index=False)
    pd.DataFrame(status).to_csv(tmp_path / "run_status.csv", index=False)
    return tmp_path


def _cfg(**validation):
    return validate_config({"validation": {"required": ["consistency_all_runs_converged"], **validation}})


def test_every_paper_target_gets_a_verdict_and_exact_values_agree(tmp_path):
    tree = _write_tree(tmp_path)
    table = validate(_cfg(), tree / "summary.csv", tree / "run_status.csv", tree / "runs")
    ids = set(table["id"])
    assert {t["id"] for t in paper_targets()} <= ids
    assert table.set_index("id").loc["tens_modulus_model_from_f_over_a", "paper_value"] == "3559.2"  # 76500 / 42.9866 / 0.5
    numeric = table[table.kind == "paper target"].set_index("id")
    for tid in ("nuc_eps1_susp_comp", "shear_force_flat", "ko_susp_tens_noaf", "tens_modulus_exp"):  # 3170 in 2600 +/- 700
        assert numeric.loc[tid, "verdict"] == AGREES, tid
    assert numeric.loc["mesh_refinement", "verdict"] == NOT_COMPUTED  # no convergence study given
    assert numeric.loc["flat_vs_adherent", "verdict"] == AGREES  # the synthetic flat curve is 5x the adherent one
    rows = table.set_index("id")
    assert rows.loc["stiffening_suspended_compression_hybrid", "verdict"] == AGREES  # F = d + d^2 stiffens
    assert rows.loc["consistency_all_runs_converged", "verdict"] == AGREES
    assert rows.loc["consistency_plate_forces_balance", "verdict"] == AGREES
    assert bool(rows.loc["consistency_all_runs_converged", "required"])
    assert check(_cfg(), _save(table, tmp_path), tree / "run_status.csv") == []


def _save(table, tmp_path):
    path = tmp_path / "validation.csv"
    table.to_csv(path, index=False)
    return path


def test_values_beyond_the_tolerance_differ_and_failed_runs_fail_the_check(tmp_path):
    tree = _write_tree(tmp_path, scale=1.3, failed=[("suspended", "tension", "no_CSK")])
    cfg = _cfg(tolerances={"nuc_eps1_susp_comp": {"relative": 0.5, "reason": "wide on purpose"}})
    table = validate(cfg, tree / "summary.csv", tree / "run_status.csv", tree / "runs").set_index("id")
    assert table.loc["nuc_eps1_susp_tens", "verdict"] == DIFFERS  # 30% off, default tolerance 10%
    assert table.loc["nuc_eps1_susp_comp", "verdict"] == AGREES  # its own 50% tolerance
    assert table.loc["nuc_eps1_susp_comp", "tolerance_rule"].endswith("wide on purpose")
    assert table.loc["tens_modulus_exp", "verdict"] == DIFFERS  # 1.3 x 3170 Pa = 4121 Pa, outside 2600 +/- 700
    assert table.loc["consistency_all_runs_converged", "verdict"] == DIFFERS
    problems = check(cfg, _save(table.reset_index(), tmp_path), tree / "run_status.csv")
    assert any("suspended/tension/no_CSK failed" in p for p in problems)
    assert any("consistency_all_runs_converged" in p for p in problems)


def test_report_lists_failed_runs_and_verdicts(tmp_path):
    tree = _write_tree(tmp_path, failed=[("suspended", "tension", "no_CSK")])
    cfg = _cfg()
    validate(cfg, tree / "summary.csv", tree / "run_status.csv", tree / "runs").to_csv(tree / "validation.csv", index=False)
    index = build_report(cfg, tree, tree / "report", experimental_dir=tree / "experimental")
    page = index.read_text()
    assert "did not pass" in page and "suspended/tension/no_CSK" in page.replace("</b>", "").replace("<b>", "")
    assert "Missing experimental curves" in page
    for section in ("models", "prestress", "curves", "knockouts", "strains", "validation", "convergence", "studies",
                    "provenance"):
        assert f"id='{section}'" in page or section == "prestress", section
    assert (tree / "report" / "figures" / "knockouts.png").stat().st_size > 1000


def test_study_points_and_their_changes():
    cfg = validate_config({"studies": {"s": {"runs": ["dome/shear/hybrid"], "overrides": {"mesh.size_factor": 3.0},
                                             "sweep": {"key": "materials.actin_filament.prestrain",
                                                       "values": [0.0, -0.24]}}}})
    points = expand_studies(cfg)
    assert [p.name for p in points] == ["prestrain_0.0", "prestrain_-0.24"]
    assert points[1].root == "results/studies/s/prestrain_-0.24"
    assert points[1].config["materials"]["actin_filament"]["prestrain"] == -0.24
    assert points[1].config["mesh"]["size_factor"] == 3.0
    assert ("flat", "shear", "hybrid") in points[0].runs  # the dome's reference run joins
    assert point_name("topology.af_pairs", "layers_and_verticals") == "af_pairs_layers_and_verticals"
    table = pd.DataFrame({"point": ["a", "b"], "swept_value": [2.0, 1.0], "model": "flat", "case": "shear",
                          "variant": "hybrid", "quantity": "nucleus_max_eps1", "value": [0.10, 0.104], "unit": "1"})
    ch = point_changes(table)
    assert ch["relative_change"].iloc[0] == pytest.approx(0.04)
    assert (ch["from_point"].iloc[0], ch["to_point"].iloc[0]) == ("a", "b")


def test_status_json_of_a_run_is_read_by_collect(tmp_path):
    from endopipe.results.collect import collect_summaries

    run = tmp_path / "runs" / "flat" / "shear" / "hybrid"
    run.mkdir(parents=True)
    (run / "status.json").write_text(json.dumps({"model": "flat", "case": "shear", "variant": "hybrid",
                                                 "status": "failed", "message": "boom", "wall_time_s": 3.0}))
    df = collect_summaries([run / "status.json"], tmp_path / "summary.csv", tmp_path / "run_status.csv")
    assert df.to_dict("records") == [{"model": "flat", "case": "shear", "variant": "hybrid", "quantity": "converged",
                                      "value": 0.0, "unit": "1"}]
    assert pd.read_csv(tmp_path / "run_status.csv")["status"].tolist() == ["failed"]


def test_a_run_loaded_less_than_the_paper_is_not_compared(tmp_path):
    tree = _write_tree(tmp_path)
    summary = pd.read_csv(tree / "summary.csv")
    extra = pd.DataFrame([("flat", "compression", "hybrid", "max_deformation", 0.25, "1"),
                          ("suspended", "compression", "hybrid", "max_deformation", 0.5, "1")], columns=summary.columns)
    pd.concat([summary, extra]).to_csv(tree / "summary.csv", index=False)
    table = validate(_cfg(), tree / "summary.csv", tree / "run_status.csv", tree / "runs").set_index("id")
    assert table.loc["nuc_eps1_flat_comp", "verdict"] == NOT_COMPUTED
    assert "loads to 0.25" in table.loc["nuc_eps1_flat_comp", "note"]
    assert table.loc["nuc_eps1_susp_comp", "verdict"] == AGREES


def test_no_study_job_runs_twice(tmp_path, monkeypatch):
    """A point identical to the main config reads results/; points of two studies with the same
    config share the first one's tree, which runs the union of their jobs; a point takes only its
    own runs from its tree."""
    from endopipe.results.study_results import study_table
    from endopipe.config.studies import tree_jobs

    cfg = validate_config({"studies": {
        "conv": {"runs": ["flat/shear/hybrid"], "sweep": {"key": "mesh.size_factor", "values": [2.0, 1.0]}},
        "ko": {"runs": ["suspended/tension/no_AF"], "overrides": {"mesh.size_factor": 2.0}},
        "off_main": {"runs": ["flat/shear/hybrid"], "overrides": {"materials.cytoplasm.shear_modulus_Pa": 85.0}}}})
    by_name = {(p.study, p.name): p for p in expand_studies(cfg)}
    coarse, default = by_name["conv", "size_factor_2.0"], by_name["conv", "size_factor_1.0"]
    assert default.root == "results" and coarse.root == "results/studies/conv/size_factor_2.0"
    assert by_name["ko", "base"].root == coarse.root  # same config as conv at size 2
    assert tree_jobs(by_name.values(), coarse.root) == (("flat", "shear", "hybrid"), ("suspended", "tension", "no_AF"))
    assert by_name["off_main", "base"].root == "results/studies/off_main/base"
    # a run the main config does not have (a variant left out) keeps the point off the main tree
    cfg_hybrid_only = validate_config({"cases": {"suspended": {"tension": {"variants": ["hybrid"]}}},
                                       "studies": {"conv": {"runs": ["suspended/tension/no_AF"],
                                                            "sweep": {"key": "mesh.size_factor", "values": [1.0]}}}})
    assert expand_studies(cfg_hybrid_only)[0].root == "results/studies/conv/size_factor_1.0"
    # the table of a study takes each point's own runs, also from the shared trees
    rows = [("flat", "shear", "hybrid", "nucleus_max_eps1", 0.03, "1"),
            ("suspended", "tension", "no_AF", "nucleus_max_eps1", 0.2, "1")]
    for root in ("results", coarse.root):
        (tmp_path / root).mkdir(parents=True)
        pd.DataFrame(rows, columns=["model", "case", "variant", "quantity", "value", "unit"]).to_csv(
            tmp_path / root / "summary.csv", index=False)
    monkeypatch.chdir(tmp_path)
    conv = study_table(cfg, "conv", [f"{root}/summary.csv" for root in ("results", coarse.root)])
    assert sorted(conv["point"]) == ["size_factor_1.0", "size_factor_2.0"] and set(conv["model"]) == {"flat"}


def test_report_explains_a_low_flat_compression_strain(tmp_path):
    """A differing flat-compression nucleus strain gets the constant-volume closed form
    eps1 = -eps3 / 2 from the run's own eps3 beside it."""
    tree = _write_tree(tmp_path, scale=0.3)
    summary = pd.read_csv(tree / "summary.csv")
    extra = pd.DataFrame([("flat", "compression", "hybrid", "nucleus_min_eps3", -0.52, "1")], columns=summary.columns)
    pd.concat([summary, extra]).to_csv(tree / "summary.csv", index=False)
    cfg = _cfg()
    table = validate(cfg, tree / "summary.csv", tree / "run_status.csv", tree / "runs")
    assert table.set_index("id").loc["nuc_eps1_flat_comp", "verdict"] == DIFFERS
    table.to_csv(tree / "validation.csv", index=False)
    page = build_report(cfg, tree, tree / "report", experimental_dir=tree / "experimental").read_text()
    assert "Flat compression nucleus strain</b> (ours 0.075, paper 0.25)" in page
    assert "= 0.26, within the comparison's tolerance of the paper's 0.25 (+4%)" in page
    # the differing shear force: G gamma A and the side faces' membrane share, each in closed form
    m = cfg["materials"]["membrane"]
    g_gamma_a = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"] * 0.15 * 1.5 * 3**0.5 * 12.5**2
    share = (2.25 if m["wrinkling"] else 3.0) * m["shear_modulus_Pa"] * m["thickness_um"] * 0.15 * 12.5
    assert f"= {g_gamma_a:.4g} pN, already" in page and f"adds in closed form {share:.4g} pN" in page
    assert f"alone give about {g_gamma_a + share:.4g} pN" in page and "an upper bound of their share" in page
    # an eps3 whose constant-volume eps1 is far from the paper's is not called "about the paper's value"
    summary = pd.read_csv(tree / "summary.csv")
    summary.loc[summary.quantity == "nucleus_min_eps3", "value"] = -0.2
    summary.to_csv(tree / "summary.csv", index=False)
    page = build_report(cfg, tree, tree / "report", experimental_dir=tree / "experimental").read_text()
    assert "= 0.1, not the paper's 0.25 either (-60%)" in page


@pytest.mark.parametrize("peak, p99, force, verdict", [
    (0.035, 0.031, 0.002, AGREES),      # the paper's increase of 3-4%
    (0.004, 0.003, 0.001, DIFFERS),     # a converged mesh is not the paper's mesh error
    (0.031, 0.095, 0.002, DIFFERS),     # the p99 strain moves by 9.5%
    (-0.035, 0.010, 0.002, DIFFERS),    # a decrease is not the paper's increase
    (0.030, 0.020, -0.060, DIFFERS),    # the force moves by 6%
])
def test_mesh_refinement_compares_each_main_quantity_with_the_papers_3_to_4_percent(tmp_path, peak, p99, force, verdict):
    tree = _write_tree(tmp_path)
    changes = tmp_path / "changes.csv"
    rows = [("nucleus_max_eps1", peak), ("nucleus_eps1_p99", p99), ("reaction_force_at_max", force),
            ("nucleus_min_eps3", 0.5)]  # not a main quantity: ignored
    pd.DataFrame([{"from_point": "size_factor_2.0", "to_point": "size_factor_1.0", "model": "suspended",
                   "case": "tension", "variant": "hybrid", "quantity": q, "relative_change": v} for q, v in rows]
                 ).to_csv(changes, index=False)
    table = validate(validate_config({}), tree / "summary.csv", tree / "run_status.csv", tree / "runs", changes)
    row = table.set_index("id").loc["mesh_refinement"]
    assert row["verdict"] == verdict
    assert float(row["ours"]) == max((peak, p99, force), key=abs)
    assert "nucleus_eps1_p99" in row["note"]
