"""Studies with named points (`studies.<name>.points`): several settings per point.

A points study has one tree per named point, results/studies/{study}/{point}/, whose config is
the main config with the study's overrides and then the point's (the point's key wins); the
point's name is its swept value.  Points with the config of the main tree or of an earlier
point share that tree.  Its keys are checked like overrides, and errors name the point.
"""
from __future__ import annotations

import pandas as pd
import pytest

from endopipe.config import ConfigError, validate_config
from endopipe.config.studies import expand_studies, tree_jobs
from endopipe.results.study_results import collect_study, study_figure, study_table

P = "materials.actin_filament.prestrain"
G = "materials.cytoplasm.shear_modulus_Pa"
RUNS = ["suspended/tension/hybrid", "suspended/tension/no_CSK"]


def _cfg(points, overrides=None, runs=RUNS, **more):
    spec = {"runs": runs, "points": points}
    if overrides is not None:
        spec["overrides"] = overrides
    return validate_config({"studies": {"readings": spec, **more}})


def _problems(points, **spec):
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"readings": {"runs": RUNS, "points": points, **spec}}})
    return info.value.problems


# -------------------------------------------------------------------- expansion
def test_a_points_study_has_one_tree_per_named_point_with_its_overrides():
    cfg = _cfg({"default": {}, "no_prestrain": {P: 0.0}, "soft_and_no_prestrain": {P: 0.0, G: 85.0},
                "fine": {"mesh.size_factor": 2.0}}, overrides={"mesh.size_factor": 3.0})
    points = expand_studies(cfg)
    assert [(p.study, p.name, p.value) for p in points] == [
        ("readings", "default", "default"), ("readings", "no_prestrain", "no_prestrain"),
        ("readings", "soft_and_no_prestrain", "soft_and_no_prestrain"), ("readings", "fine", "fine")]
    assert [p.root for p in points] == [f"results/studies/readings/{p.name}" for p in points]
    settings = [(p.config["mesh"]["size_factor"], p.config["materials"]["actin_filament"]["prestrain"],
                 p.config["materials"]["cytoplasm"]["shear_modulus_Pa"]) for p in points]
    # every point has the study's overrides; a point's key wins over the same key there
    assert settings == [(3.0, -0.24, 170.0), (3.0, 0.0, 170.0), (3.0, 0.0, 85.0), (2.0, -0.24, 170.0)]
    assert all(p.runs == (("suspended", "tension", "hybrid"), ("suspended", "tension", "no_CSK")) for p in points)
    assert all(p.config["studies"] == {} for p in points)


def test_points_with_the_config_of_the_main_tree_or_an_earlier_point_share_it():
    cfg = _cfg({"default": {}, "same_as_default": {"mesh.size_factor": 1.0}, "coarse": {"mesh.size_factor": 2.0},
                "coarse_again": {"mesh.size_factor": 2}},
               conv={"runs": ["flat/shear/hybrid"], "sweep": {"key": "mesh.size_factor", "values": [2.0]}})
    by_name = {(p.study, p.name): p for p in expand_studies(cfg)}
    assert by_name["readings", "default"].root == by_name["readings", "same_as_default"].root == "results"
    coarse = by_name["readings", "coarse"]
    assert coarse.root == coarse.folder == "results/studies/readings/coarse"
    assert by_name["readings", "coarse_again"].root == coarse.root
    assert by_name["readings", "coarse_again"].folder == "results/studies/readings/coarse_again"
    assert by_name["conv", "size_factor_2.0"].root == coarse.root  # another study's point with that config
    assert tree_jobs(by_name.values(), coarse.root) == (("suspended", "tension", "hybrid"),
                                                        ("suspended", "tension", "no_CSK"), ("flat", "shear", "hybrid"))


def test_point_names_may_hold_dots_plus_and_minus():
    cfg = _cfg({"G_85.0": {G: 85.0}, "a+b": {P: 0.0}, "_x-1": {P: -0.1}, "2nd": {P: -0.2}})
    assert [p.folder for p in expand_studies(cfg)] == [f"results/studies/readings/{n}"
                                                       for n in ("G_85.0", "a+b", "_x-1", "2nd")]


# -------------------------------------------------------------------- errors
def test_points_and_sweep_together_are_rejected_naming_the_study_and_the_fix():
    problems = _problems({"a": {P: 0.0}}, sweep={"key": G, "values": [85.0]})
    assert problems == [problems[0]] and problems[0].startswith("studies.readings: both sweep and points given")
    assert "give either sweep" in problems[0] and "or points" in problems[0]


@pytest.mark.parametrize("name", ["bad/name", ".hidden", "-x", "+y", "two words", ""])
def test_a_point_name_that_is_no_folder_name_is_rejected(name):
    problems = _problems({"ok": {}, name: {P: 0.0}})
    assert problems == [f"studies.readings.points.{name}: {name!r} -- not a valid name here: must be letters, "
                        "digits, _, ., + and -, starting with a letter, digit or _ (a folder name)"]


def test_an_unknown_point_key_is_named_with_its_point_and_a_did_you_mean():
    problems = _problems({"ok": {P: 0.0}, "typo": {"mesh.size_factr": 2.0}})
    assert problems == ["studies.readings.points.typo.mesh.size_factr: 'mesh.size_factr' -- not a config setting "
                        "of study readings (give a full dotted path like materials.actin_filament.prestrain); "
                        "did you mean mesh.size_factor?"]


@pytest.mark.parametrize("key", ["studies.x.enabled", "validation.required", "results_root"])
def test_a_point_cannot_change_what_a_study_cannot(key):
    (line,) = _problems({"a": {key: 1}})
    assert line.startswith(f"studies.readings.points.a.{key}: {key!r} -- a study cannot change {key.split('.')[0]}")


def test_an_invalid_point_value_names_the_point_and_its_key_once():
    problems = _problems({"ok": {P: 0.0}, "too_much": {P: -1.5, G: 85.0}, "also_bad": {P: -1.5}})
    assert problems == [
        f"studies.readings.points.too_much.{P}: -1.5 -- gives an invalid config: {P}: -1.5 -- must be > -1 "
        "(a prestrain of -100% or less is not a strain)",
        f"studies.readings.points.also_bad.{P}: -1.5 -- gives an invalid config: {P}: -1.5 -- must be > -1 "
        "(a prestrain of -100% or less is not a strain)"]


def test_a_check_across_keys_names_the_point_key_that_broke_it():
    (line,) = _problems({"small_cell": {"geometry.suspended.cell_diameter_um": 2.0}})
    assert line.startswith("studies.readings.points.small_cell.geometry.suspended.cell_diameter_um: 2.0 -- gives "
                           "an invalid config: geometry.suspended.nucleus_diameter_um"), line


def test_a_bad_study_override_is_named_once_and_a_point_may_replace_it():
    problems = _problems({"a": {}, "b": {G: 85.0}}, overrides={P: -1.5})
    assert problems == [f"studies.readings.overrides.{P}: -1.5 -- gives an invalid config: {P}: -1.5 -- must be "
                        "> -1 (a prestrain of -100% or less is not a strain)"]
    cfg = _cfg({"fixed": {P: 0.0}}, overrides={P: -1.5})  # every point replaces the bad value: valid
    assert expand_studies(cfg)[0].config["materials"]["actin_filament"]["prestrain"] == 0.0


def test_a_point_that_is_no_mapping_is_rejected():
    assert _problems({"a": None}) == ["studies.readings.points.a: null (empty) -- must be a mapping of keys to values"]


# -------------------------------------------------------------------- collect-study
def _write_summary(root, rows):
    root.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows, columns=["model", "case", "variant", "quantity", "value", "unit"]).to_csv(
        root / "summary.csv", index=False)


def test_collect_study_of_a_points_study(tmp_path, monkeypatch):
    """One row per point, run and quantity, the point's name as swept value; a point on the main
    tree takes only its own runs from it; changes go from point to point; the plot's x axis is
    the point names."""
    cfg = _cfg({"default": {}, "no_prestrain": {P: 0.0}, "soft_and_no_prestrain": {P: 0.0, G: 85.0}},
               runs=["suspended/tension/hybrid"])
    points = expand_studies(cfg)
    assert points[0].root == "results"
    monkeypatch.chdir(tmp_path)
    force = {"default": 100.0, "no_prestrain": 80.0, "soft_and_no_prestrain": 40.0}
    for p in points:
        rows = [("suspended", "tension", "hybrid", "reaction_force_at_max", force[p.name], "pN")]
        if p.root == "results":  # the main tree holds other runs too
            rows.append(("flat", "shear", "hybrid", "reaction_force_at_max", 7.0, "pN"))
        _write_summary(tmp_path / p.root, rows)
    out = tmp_path / "results" / "studies" / "readings"
    out.mkdir(parents=True, exist_ok=True)
    summaries = [f"{p.root}/summary.csv" for p in points]
    table = collect_study(cfg, "readings", summaries, out / "study_summary.csv", out / "changes.csv",
                          out / "plot.png")
    written = pd.read_csv(out / "study_summary.csv", keep_default_na=False)
    assert list(written.columns[:5]) == ["study", "point", "swept_key", "swept_value", "point_overrides"]
    assert written[["point", "swept_key", "swept_value", "point_overrides", "model", "value"]].values.tolist() == [
        ["default", "point", "default", "", "suspended", 100.0],
        ["no_prestrain", "point", "no_prestrain", f"{P}=0.0", "suspended", 80.0],
        ["soft_and_no_prestrain", "point", "soft_and_no_prestrain", f"{P}=0.0; {G}=85.0", "suspended", 40.0]]
    assert len(table) == 3
    changes = pd.read_csv(out / "changes.csv")
    assert changes[["from_point", "to_point", "from_swept_value", "to_swept_value"]].values.tolist() == [
        ["default", "no_prestrain", "default", "no_prestrain"],
        ["no_prestrain", "soft_and_no_prestrain", "no_prestrain", "soft_and_no_prestrain"]]
    assert changes["relative_change"].tolist() == pytest.approx([-0.2, -0.5])
    assert (out / "plot.png").stat().st_size > 1000
    (ax,) = study_figure(cfg, "readings", table).axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["default", "no_prestrain", "soft_and_no_prestrain"]
    assert ax.get_xlabel() == "point"
    assert list(ax.get_lines()[0].get_ydata()) == [100.0, 80.0, 40.0]


def test_study_table_of_a_points_study_needs_every_points_summary(tmp_path, monkeypatch):
    cfg = _cfg({"a": {P: 0.0}, "b": {P: -0.1}}, runs=["suspended/tension/hybrid"])
    monkeypatch.chdir(tmp_path)
    _write_summary(tmp_path / "results/studies/readings/a", [("suspended", "tension", "hybrid", "x", 1.0, "1")])
    with pytest.raises(ValueError, match="no summary.csv given for point b"):
        study_table(cfg, "readings", ["results/studies/readings/a/summary.csv"])
