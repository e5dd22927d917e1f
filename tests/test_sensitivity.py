"""Sensitivity studies (`studies.<name>.sensitivity`): sampling, expansion, analysis, bad input.

The analysis path (`endopipe.results.sensitivity.analyse`) is checked on the Ishigami function,
whose Sobol' indices are known in closed form (Ishigami & Homma 1990; Saltelli et al. 2010),
sampled through the same unit-cube sampling and value mapping the studies use; the collection
path (study_summary rows -> outputs -> indices) on outputs of known dependence.
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

from endopipe.config import ConfigError, validate_config
from endopipe.config.canonical import canonical_json
from endopipe.config.sensitivity import salib_problem, sensitivity_section, unit_sample, unit_to_value
from endopipe.config.studies import expand_studies
from endopipe.results.sensitivity import analyse, analyse_study, dominant_parameters
from endopipe.results.study_runs import SAMPLE_FAILURE_REASON, study_counts, study_run_status

G = "materials.cytoplasm.shear_modulus_Pa"
K = "materials.cytoplasm.bulk_modulus_Pa"
NG, NK = "materials.nucleus.shear_modulus_Pa", "materials.nucleus.bulk_modulus_Pa"
P = "materials.actin_filament.prestrain"
RUNS = ["suspended/compression/hybrid", "suspended/compression/no_CSK", "flat/shear/hybrid"]
PARAMETERS = {
    "cytoplasm_g": {"key": G, "range": [85.0, 340.0], "distribution": "log_uniform"},
    "k_over_g": {"key": K, "ratio_to": G, "range": [5.0, 40.0]},
    "nucleus_g": {"key": [NG, NK], "times": [0.5, 2.0], "distribution": "log_uniform"},
    "af_prestrain": {"key": P, "range": [-0.3, -0.1]},
}
OUTPUTS = {"ratio": {"run": "suspended/compression/no_CSK", "quantity": "force_ratio_to_hybrid",
                     "target": "ko_susp_comp_nocsk"},
           "shear": {"run": "flat/shear/hybrid", "quantity": "shear_force_pN"}}


def _spec(method="morris", samples=2, parameters=None, outputs=None, runs=RUNS, **more):
    return {"runs": runs, "overrides": {"mesh.size_factor": 3.0},
            "sensitivity": {"method": method, "samples": samples, "seed": 3, "resamples": 100,
                            "parameters": copy.deepcopy(parameters or PARAMETERS),
                            "outputs": copy.deepcopy(outputs or OUTPUTS), **more}}


def _cfg(**spec):
    return validate_config({"studies": {"screen": _spec(**spec)}})


def _problems(study: dict) -> list[str]:
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"screen": study}})
    return info.value.problems


# -------------------------------------------------------------------- sampling and expansion
def test_a_morris_study_has_r_times_k_plus_1_points_with_the_sampled_values():
    cfg = _cfg()
    points = expand_studies(cfg)
    assert [p.name for p in points] == [f"sample_{i:04d}" for i in range(2 * (4 + 1))]
    unit = unit_sample(canonical_json(sensitivity_section(cfg["studies"]["screen"])))
    for p, u in zip(points, unit):
        m = p.config["materials"]
        g = 85.0 * 4.0 ** u[0]  # log-uniform over [85, 340]
        assert m["cytoplasm"]["shear_modulus_Pa"] == pytest.approx(g, rel=1e-12)
        # K/G is the ratio to the point's own G; the nucleus's G and K are scaled by one factor
        assert m["cytoplasm"]["bulk_modulus_Pa"] == pytest.approx((5.0 + 35.0 * u[1]) * g, rel=1e-12)
        factor = 0.5 * 4.0 ** u[2]
        assert (m["nucleus"]["shear_modulus_Pa"], m["nucleus"]["bulk_modulus_Pa"]) == pytest.approx(
            (1700.0 * factor, 27770.0 * factor), rel=1e-12)
        assert m["actin_filament"]["prestrain"] == pytest.approx(-0.3 + 0.2 * u[3], abs=1e-12)
        assert p.config["mesh"]["size_factor"] == 3.0  # the study's overrides hold in every sample
        assert p.runs == tuple(tuple(r.split("/")) for r in RUNS)
    # Morris: consecutive points of a trajectory differ in exactly one parameter, by one grid step
    steps = np.abs(np.diff(np.asarray(unit), axis=0))
    for t in range(2):
        within = steps[t * 5:t * 5 + 4]
        assert ((within > 1e-12).sum(axis=1) == 1).all()
        assert np.allclose(within.max(axis=1), 2.0 / 3.0)  # 4 levels: Delta = p / (2 (p - 1))


def test_a_sobol_study_has_n_times_k_plus_2_points():
    assert len(expand_studies(_cfg(method="sobol", samples=8))) == 8 * (4 + 2)


def test_the_same_config_gives_the_same_samples_and_another_seed_others():
    def values(cfg):
        return [canonical_json(p.config["materials"]) for p in expand_studies(cfg)]

    unit_sample.cache_clear()
    first = values(_cfg())
    unit_sample.cache_clear()
    assert values(_cfg()) == first
    assert values(_cfg(seed=4)) != first


def test_unit_to_value_maps_the_unit_interval_onto_the_range():
    assert unit_to_value({"range": [2.0, 8.0]}, 0.5) == 5.0
    assert unit_to_value({"range": [2.0, 8.0], "distribution": "log_uniform"}, 0.5) == pytest.approx(4.0)
    assert unit_to_value({"times": [0.1, 10.0], "distribution": "log_uniform"}, 0.0) == pytest.approx(0.1)


# -------------------------------------------------------------------- the analysis, on closed forms
def _ishigami(x, a=7.0, b=0.1):
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def _ishigami_indices(a=7.0, b=0.1):
    """Closed-form S1 and ST of the Ishigami function on [-pi, pi]^3."""
    v1 = 0.5 * (1 + b * math.pi ** 4 / 5) ** 2
    v2 = a ** 2 / 8
    v13 = b ** 2 * math.pi ** 8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1 / v, v2 / v, 0.0]), np.array([(v1 + v13) / v, v2 / v, v13 / v])


def test_ishigami_sobol_indices_through_the_sampling_and_analysis_of_the_studies():
    names = ["x1", "x2", "x3"]
    params = {n: {"key": "unused", "range": [-math.pi, math.pi]} for n in names}
    sens = {"method": "sobol", "samples": 1024, "seed": 1, "parameters": params}
    unit = np.asarray(unit_sample(canonical_json(sens)))
    x = np.column_stack([[unit_to_value(params[n], u) for u in unit[:, i]] for i, n in enumerate(names)])
    idx, used, note = analyse("sobol", names, unit, _ishigami(x), resamples=200, seed=1)
    s1, st = _ishigami_indices()
    assert used == 1024 * 5 and note == ""
    assert np.allclose(s1, [0.3139, 0.4424, 0.0], atol=1e-4) and np.allclose(st, [0.5576, 0.4424, 0.2437], atol=1e-4)
    # within the bootstrap interval, widened by a floor for the interval's own sampling error
    assert (np.abs(idx["S1"] - s1) <= np.maximum(2 * idx["S1_conf"], 0.02)).all()
    assert (np.abs(idx["ST"] - st) <= np.maximum(2 * idx["ST_conf"], 0.02)).all()
    # x3 acts only through its interaction with x1: no first-order effect, a clear total one
    assert abs(idx["S1"].iloc[2]) < 0.05 and idx["ST"].iloc[2] > 0.15


def test_morris_statistics_of_complete_trajectories_are_salibs():
    """Our elementary effects (which can drop single steps) give SALib's mu, mu*, sigma and the
    same bootstrap interval on complete trajectories (the Ishigami function, 20 trajectories)."""
    from SALib.analyze import morris

    names = ["x1", "x2", "x3"]
    params = {n: {"key": "unused", "range": [-math.pi, math.pi]} for n in names}
    sens = {"method": "morris", "samples": 20, "levels": 4, "seed": 5, "parameters": params}
    unit = np.asarray(unit_sample(canonical_json(sens)))
    y = _ishigami(-math.pi + 2 * math.pi * unit)
    ours, used, note = analyse("morris", names, unit, y, resamples=200, seed=7)
    theirs = morris.analyze(salib_problem(names), unit, y, num_resamples=200, num_levels=4, seed=7)
    assert used == 80 and note == ""
    for column in ("mu", "mu_star", "sigma", "mu_star_conf"):
        assert ours[column].to_numpy() == pytest.approx(np.asarray(theirs[column]), rel=1e-12), column
    # x2 enters additively and x3 only through x1: x1 and x2 outrank x3
    assert ours["mu_star"].iloc[2] < min(ours["mu_star"].iloc[0], ours["mu_star"].iloc[1])


def test_an_output_of_one_parameter_gives_the_others_no_index():
    names = ["a", "b", "c"]
    params = {n: {"key": "unused", "range": [0.0, 1.0]} for n in names}
    for method, samples in (("sobol", 256), ("morris", 10)):
        sens = {"method": method, "samples": samples, "levels": 4, "seed": 2, "parameters": params}
        unit = np.asarray(unit_sample(canonical_json(sens)))
        y = np.exp(2.0 * unit[:, 1])  # b alone
        idx, _, _ = analyse(method, names, unit, y, resamples=100)
        if method == "sobol":
            assert idx["ST"].iloc[1] > 0.95
            assert (idx["ST"].iloc[[0, 2]].abs() < 0.01).all()
        else:
            assert idx["mu_star"].iloc[1] > 1.0
            assert (idx["mu_star"].iloc[[0, 2]] == 0.0).all()


def _summary_table(cfg, values_of):
    """A study_summary table whose outputs are functions of each point's sampled unit coordinates."""
    spec = cfg["studies"]["screen"]
    unit = unit_sample(canonical_json(sensitivity_section(spec)))
    rows = []
    for p, u in zip(expand_studies(cfg), unit):
        for (model, case, variant, quantity, unit_name), value in values_of(np.asarray(u)).items():
            rows.append({"study": "screen", "point": p.name, "model": model, "case": case, "variant": variant,
                         "quantity": quantity, "value": value, "unit": unit_name})
    return pd.DataFrame(rows)


def test_the_collection_path_finds_each_output_and_its_known_effects():
    cfg = _cfg(samples=3)

    def values(u):
        return {("suspended", "compression", "no_CSK", "force_ratio_to_hybrid", "1"): 0.6 + 0.3 * u[3],
                ("suspended", "compression", "no_CSK", "reaction_force_at_max", "pN"): 1.0,
                ("flat", "shear", "hybrid", "shear_force_pN", "pN"): 1000.0 * u[0] + 10.0 * u[2]}

    samples, indices, ranges = analyse_study(cfg, "screen", _summary_table(cfg, values))
    mu = indices.set_index(["output", "parameter"])["mu_star"]
    # linear in the unit coordinates: every elementary effect is the coefficient itself
    assert mu["ratio", "af_prestrain"] == pytest.approx(0.3) and mu["ratio", "cytoplasm_g"] == 0.0
    assert mu["shear", "cytoplasm_g"] == pytest.approx(1000.0) and mu["shear", "nucleus_g"] == pytest.approx(10.0)
    assert dominant_parameters(indices, "shear") == [("cytoplasm_g", pytest.approx(1000.0))]
    row = ranges.set_index("output").loc["ratio"]
    assert (row["min"], row["max"], row["paper_value"]) == (pytest.approx(0.6), pytest.approx(0.9), 0.68)
    assert row["reaches_paper_value"] == "yes" and row["closest_value"] == pytest.approx(0.7)
    assert samples["shear"].to_numpy() == pytest.approx(1000.0 * samples["u_cytoplasm_g"]
                                                        + 10.0 * samples["u_nucleus_g"])


def test_a_failed_sample_drops_its_morris_steps_and_leaves_a_sobol_output_unanalysed():
    names = ["a", "b"]
    unit = np.asarray(unit_sample(canonical_json(
        {"method": "morris", "samples": 3, "levels": 4, "seed": 0,
         "parameters": {n: {"key": "x", "range": [0, 1]} for n in names}})))
    y = 2.0 * unit[:, 0]
    y[4] = np.nan  # a point of the second trajectory
    idx, used, note = analyse("morris", names, unit, y, resamples=50)
    # the two steps with that point at one end are dropped, not the whole trajectory
    assert used == 8 and note == "2 of 6 steps dropped (a failed run at one end)"
    assert idx["mu_star"].iloc[0] == pytest.approx(2.0) and idx["mu_star"].iloc[1] == 0.0
    y = np.ones(2 * 4)
    y[0] = np.nan
    idx, used, note = analyse("sobol", names, np.zeros((8, 2)), y)
    assert "not analysed" in note and idx["parameter"].tolist() == names and "ST" not in idx


def test_a_failed_sample_run_is_a_result_not_a_failure_of_the_check(tmp_path):
    cfg = _cfg()
    points = expand_studies(cfg)
    folder = tmp_path / "studies" / "screen" / points[0].name
    folder.mkdir(parents=True)
    pd.DataFrame([{"model": m, "case": c, "variant": v, "status": "failed" if v == "no_CSK" else "converged"}
                  for m, c, v in points[0].runs]).to_csv(folder / "run_status.csv", index=False)
    counts = study_counts(study_run_status(cfg, tmp_path))
    assert len(counts["unexpected"]) == 0 and len(counts["stale"]) == 0
    assert counts["expected"]["expected_reason"].tolist() == [SAMPLE_FAILURE_REASON]


# -------------------------------------------------------------------- bad input, before any job
@pytest.mark.parametrize("change, expected", [
    (lambda s: s["sensitivity"]["parameters"].update(bad={"key": "materials.cytoplasm.stiffness", "range": [1, 2]}),
     "studies.screen.sensitivity.parameters.bad.key: 'materials.cytoplasm.stiffness' -- not a config setting"),
    (lambda s: s["sensitivity"]["parameters"]["af_prestrain"].update(range=[-0.1, -0.3]),
     "studies.screen.sensitivity.parameters.af_prestrain.range: [-0.1, -0.3] -- needs lo < hi"),
    (lambda s: s["sensitivity"]["parameters"]["cytoplasm_g"].update(range=[0.0, 340.0]),
     "studies.screen.sensitivity.parameters.cytoplasm_g.range: [0, 340] -- a log_uniform range must lie above 0"),
    (lambda s: s["sensitivity"]["outputs"].update(x={"run": "flat/shear/hybrid", "quantity": "shear_forse_pN"}),
     "studies.screen.sensitivity.outputs.x.quantity: 'shear_forse_pN' -- not a summary quantity of flat/shear; "
     "did you mean shear_force_pN"),
    (lambda s: s.update(runs=["suspended/compression/no_CSK", "flat/shear/hybrid"]),
     "studies.screen.sensitivity.outputs.ratio: force_ratio_to_hybrid of suspended/compression/no_CSK needs its "
     "hybrid partner: add suspended/compression/hybrid to studies.screen.runs"),
    (lambda s: s.update(runs=RUNS[:2]),
     "studies.screen.sensitivity.outputs.shear.run: 'flat/shear/hybrid' -- not one of the study's runs"),
    (lambda s: s["sensitivity"].update(method="sobol", samples=12),
     "studies.screen.sensitivity.samples: 12 -- Sobol' sampling needs a power of 2"),
    (lambda s: s["sensitivity"]["parameters"]["nucleus_g"].pop("times") and
     s["sensitivity"]["parameters"]["nucleus_g"].update(range=[850.0, 3400.0]),
     "studies.screen.sensitivity.parameters.nucleus_g.key: ['materials.nucleus.shear_modulus_Pa', "
     "'materials.nucleus.bulk_modulus_Pa'] -- several keys take one value only as factors"),
    (lambda s: s["sensitivity"]["parameters"].update(g_again={"key": G, "times": [0.5, 2.0]}),
     "studies.screen.sensitivity.parameters.g_again.key: 'materials.cytoplasm.shear_modulus_Pa' -- also set by "
     "parameter cytoplasm_g"),
    (lambda s: s["sensitivity"]["outputs"]["ratio"].update(target="ko_nothing"),
     "studies.screen.sensitivity.outputs.ratio.target: 'ko_nothing' -- not a paper target id"),
    (lambda s: s["sensitivity"]["parameters"].update(tol={"key": "validation.default_relative_tolerance",
                                                          "range": [0.05, 0.2]}),
     "studies.screen.sensitivity.parameters.tol.key: 'validation.default_relative_tolerance' -- a study cannot "
     "change validation"),
    (lambda s: s.update(sweep={"key": P, "values": [0.0]}),
     "studies.screen: sensitivity with sweep -- a sensitivity study samples its points"),
])
def test_bad_sensitivity_input_is_named_with_its_fix(change, expected):
    spec = _spec()
    change(spec)
    problems = _problems(spec)
    assert any(p.startswith(expected) for p in problems), problems


def test_a_sample_outside_a_settings_bounds_is_named_by_its_point():
    spec = _spec(parameters={"af_prestrain": {"key": P, "range": [-1.5, -0.1]}})
    problems = _problems(spec)
    assert any(p.startswith("studies.screen.sensitivity (sample_") and "materials.actin_filament.prestrain" in p
               for p in problems), problems


# -------------------------------------------------------------------- what an output may name
def test_every_quantity_a_run_writes_is_one_an_output_may_name(tmp_path):
    """endopipe.names.RUN_QUANTITIES and the case's declared quantities cover a real summary:
    a quantity added to the runs without its name there would be refused as an output."""
    from endopipe.config import load_config
    from endopipe.config.sensitivity import summary_quantity_names
    from endopipe.job.run import run_job
    from endopipe.results.collect import collect_summaries

    from conftest import COARSE, write_frame

    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["tension"].update(n_increments=2, prestress_increments=2, bond_increments=2)
    frame = write_frame("suspended", cfg, tmp_path / "frame")
    runs = []
    for variant in ("hybrid", "no_CSK"):
        out = tmp_path / "runs" / variant
        run_job("suspended", "tension", variant, cfg, frame / "m.npz", frame / "t.json", out)
        runs.append(out / "status.json")
    table = collect_summaries(runs, tmp_path / "summary.csv")
    written = set(table["quantity"])
    assert {"AF_max_force_pN", "MT_max_axial_force_pN", "secant_modulus", "force_ratio_to_hybrid"} <= written
    assert written <= summary_quantity_names("suspended", "tension"), \
        sorted(written - summary_quantity_names("suspended", "tension"))


def test_numbers_given_as_text_on_the_command_line_are_read_as_numbers():
    """Snakemake hands a nested --config value over as text (studies='{s: {sensitivity: {samples: 4}}}')."""
    spec = _spec()
    spec["sensitivity"].update(samples="3", seed="3")
    spec["sensitivity"]["parameters"]["af_prestrain"]["range"] = ["-0.3", "-0.1"]
    cfg = validate_config({"studies": {"screen": spec}})
    sens = cfg["studies"]["screen"]["sensitivity"]
    assert (sens["samples"], sens["parameters"]["af_prestrain"]["range"]) == (3, [-0.3, -0.1])
    assert len(expand_studies(cfg)) == 3 * 5


def test_the_report_section_names_each_outputs_dominant_parameters_and_its_range(tmp_path):
    from endopipe.results.report_sensitivity import dependence_section
    from endopipe.results.sensitivity import write_sensitivity

    cfg = _cfg(samples=3)

    def values(u):
        return {("suspended", "compression", "no_CSK", "force_ratio_to_hybrid", "1"): 0.9 - 0.1 * u[3],
                ("flat", "shear", "hybrid", "shear_force_pN", "pN"): 1000.0 * u[0] + 10.0 * u[2]}

    study = tmp_path / "results" / "studies" / "screen"
    study.mkdir(parents=True)
    table = _summary_table(cfg, values)
    # sample_0002's shear run failed: no row of its quantity
    table = table[~((table.point == "sample_0002") & (table.quantity == "shear_force_pN"))]
    table.to_csv(study / "study_summary.csv", index=False)
    write_sensitivity(cfg, "screen", study / "study_summary.csv", study / "sensitivity_samples.csv",
                      study / "sensitivity_indices.csv", study / "sensitivity_ranges.csv", study / "sensitivity.png")
    out = tmp_path / "report"
    (out / "figures").mkdir(parents=True)
    html = dependence_section(cfg, tmp_path / "results", out)
    assert "What the numbers depend on" in html and "15 sample points" in html
    assert "shear (shear_force_pN of flat/shear/hybrid) is decided by cytoplasm_g (mu* 1000 pN)." in html
    # the ratio's range 0.8-0.9 does not hold the paper's 0.68
    assert "ratio (force_ratio_to_hybrid of suspended/compression/no_CSK) is decided by af_prestrain" in html
    assert "does not reach the paper&#x27;s 0.68 (ko_susp_comp_nocsk)" in html
    assert "1 of 15 samples lack an output" in html and "<td class=\"point\">sample_0002</td>" in html
    assert "<td class=\"missing_outputs\">shear</td>" in html and "2 of 12 steps dropped" in \
        pd.read_csv(study / "sensitivity_indices.csv").set_index("output").loc["shear", "note"].iloc[0]
    assert (out / "figures" / "sensitivity_screen.png").is_file()
    assert (out / "sensitivity" / "screen" / "sensitivity_indices.csv").read_bytes() == \
        (study / "sensitivity_indices.csv").read_bytes()
    assert dependence_section(validate_config({}), tmp_path / "results", out) == ""
