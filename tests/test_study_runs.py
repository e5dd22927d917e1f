"""Study runs are counted apart from the main runs, each failure is named with the study points
that read it, and a failure not listed in validation.expected_failures fails the final check
(a listed one is named as expected).  On synthetic trees (no solver needed)."""
import pandas as pd

from endopipe.cli import main
from endopipe.config import dump_config, validate_config
from endopipe.results.report_headline import headline_section
from endopipe.results.study_runs import study_counts, study_run_status, study_sentence

STUDY = {"description": "Suspended tension with two MT readings.", "runs": ["suspended/tension/hybrid"],
         "points": {"default": {}, "mt_single_beam": {"topology.mt_element": "single_beam"}}}


def _cfg(tmp_path, monkeypatch, expected: dict | None = None) -> dict:
    monkeypatch.chdir(tmp_path)  # results_root is relative
    studies = {name: {"enabled": False} for name in validate_config({})["studies"]}
    studies["readings"] = STUDY
    return validate_config({"results_root": "res", "studies": studies,
                            "validation": {"expected_failures": expected or {},
                                           "required": ["consistency_all_runs_converged"]}})


def _status(path, rows):
    path.mkdir(parents=True, exist_ok=True)
    pd.DataFrame([{"model": m, "case": c, "variant": v, "status": s, "step": "prestress" if s != "converged" else "",
                   "load_fraction": 0.955 if s != "converged" else "", "message": "inverted element" if s != "converged" else ""}
                  for m, c, v, s in rows]).to_csv(path / "run_status.csv", index=False)


def _trees(tmp_path, single_beam_status="failed"):
    res = tmp_path / "res"
    _status(res, [("suspended", "tension", "hybrid", "converged")])  # the main tree
    _status(res / "studies" / "readings" / "mt_single_beam", [("suspended", "tension", "hybrid", single_beam_status)])
    pd.DataFrame([{"id": "consistency_all_runs_converged", "kind": "consistency", "verdict": "agrees", "model": "all",
                   "case": "", "variant": "", "quantity": "", "paper_value": "", "paper_plus_minus": "", "ours": 1,
                   "unit": "1", "tolerance_rule": "", "note": ""}]).to_csv(res / "validation.csv", index=False)
    return res


def _check(tmp_path, cfg, res):
    config = tmp_path / "c.yaml"
    config.write_text(dump_config(cfg))
    out = tmp_path / "check.txt"
    code = main(["check", "--config", str(config), "--validation", str(res / "validation.csv"),
                 "--run-status", str(res / "run_status.csv"), "--results", str(res), "--out", str(out)])
    return code, out


def test_a_study_failure_not_listed_fails_the_check_and_is_named(tmp_path, capsys, monkeypatch):
    cfg = _cfg(tmp_path, monkeypatch)
    res = _trees(tmp_path)
    table = study_run_status(cfg, res)
    # the default point reads the main tree (the same config): only mt_single_beam's tree is a study run
    assert table[["tree", "status", "points"]].values.tolist() == [
        ["studies/readings/mt_single_beam", "failed", "readings/mt_single_beam"]]
    counts = study_counts(table)
    assert study_sentence(counts) == "Study runs: 0 of 1 converged (1 failed unexpectedly)."
    code, out = _check(tmp_path, cfg, res)
    err = capsys.readouterr().err
    assert code == 1 and not out.exists()
    assert "study run studies/readings/mt_single_beam/suspended/tension/hybrid (points readings/mt_single_beam) failed" in err
    assert "Main runs: 1 of 1 converged. Study runs: 0 of 1 converged (1 failed unexpectedly)." in err
    top = headline_section(cfg, pd.read_csv(res / "validation.csv", keep_default_na=False),
                           pd.read_csv(res / "run_status.csv", keep_default_na=False), "c.yaml", table)
    assert "did not pass" in top and "ran cleanly" not in top and "mt_single_beam/suspended/tension/hybrid" in top


def test_a_listed_study_failure_passes_the_check_and_is_named_as_expected(tmp_path, capsys, monkeypatch):
    cfg = _cfg(tmp_path, monkeypatch, {"readings/mt_single_beam": {"runs": ["suspended/tension/hybrid"],
                                                      "reason": "inverted element in the prestress"}})
    res = _trees(tmp_path)
    code, out = _check(tmp_path, cfg, res)
    text = out.read_text()
    assert code == 0
    assert "Main runs: 1 of 1 converged. Study runs: 0 of 1 converged (1 failed as documented)." in text.splitlines()[0]
    assert ("  expected failure: studies/readings/mt_single_beam/suspended/tension/hybrid (points "
            "readings/mt_single_beam): inverted element in the prestress") in text.splitlines()
    table = study_run_status(cfg, res)
    top = headline_section(cfg, pd.read_csv(res / "validation.csv", keep_default_na=False),
                           pd.read_csv(res / "run_status.csv", keep_default_na=False), "c.yaml", table)
    assert "ran cleanly" in top and "documented to fail" in top and "inverted element in the prestress" in top
    # the list stale: the run now converges, which is said, and does not fail the check
    res = _trees(tmp_path, single_beam_status="converged")
    assert _check(tmp_path, cfg, res)[0] == 0
    table = study_run_status(cfg, res)
    assert len(study_counts(table)["stale"]) == 1
