"""Command-line interface (endopipe.cli) and the frame tables (endopipe.frame.frame_summary)."""
import json
import subprocess
import sys

import pandas as pd
import pytest
import yaml

import endopipe
from endopipe.cli import main

SUBCOMMANDS = ["check-config", "topology", "mesh", "collect-frame"]


def run(*args):
    return subprocess.run([sys.executable, "-m", "endopipe.cli", *args], capture_output=True, text=True)


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert endopipe.__version__ in capsys.readouterr().out


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_subcommand_help(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert f"endopipe {command}" in capsys.readouterr().out


def test_import_is_cheap():
    code = "import sys, endopipe, endopipe.cli; print('gmsh' in sys.modules, 'scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_check_config_prints_resolved_yaml(repo, capsys):
    assert main(["check-config", "--config", str(repo / "config" / "ci.yaml"), "--set", "mesh.seed=3"]) == 0
    cfg = yaml.safe_load(capsys.readouterr().out)
    assert cfg["mesh"]["seed"] == 3 and cfg["mesh"]["size_factor"] == 2.5
    assert cfg["geometry"]["suspended"]["cell_diameter_um"] == 7.4


def test_check_config_bad_file_exits_2_naming_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("materials:\n  actin_filament:\n    prestrain: -1.5\nmesh:\n  size_factr: 2\n")
    res = run("check-config", "--config", str(bad))
    assert res.returncode == 2
    assert "materials.actin_filament.prestrain: -1.5" in res.stderr
    assert "mesh.size_factr: unknown key" in res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""


def test_bad_set_option_exits_2(repo):
    res = run("check-config", "--config", str(repo / "config" / "config.yaml"), "--set", "mesh.size_factor=0")
    assert res.returncode == 2 and "mesh.size_factor: 0 -- must be > 0" in res.stderr
    res = run("check-config", "--config", str(repo / "config" / "config.yaml"), "--set", "nonsense")
    assert res.returncode == 2 and "key.path=value" in res.stderr


def test_unknown_model_exits_2_naming_the_choices(repo, tmp_path):
    res = run("topology", "--config", str(repo / "config" / "config.yaml"), "--model", "cube",
              "--out-json", str(tmp_path / "t.json"), "--out-png", str(tmp_path / "t.png"))
    assert res.returncode == 2
    for model in ("suspended", "adherent", "flat", "dome"):
        assert model in res.stderr


def test_collect_frame_flattens_scalars(tmp_path):
    q, t = [], []
    for model, n_af in [("suspended", 36), ("flat", 30)]:
        (tmp_path / f"{model}_quality.json").write_text(json.dumps(
            {"model": model, "n_tetrahedra": 100, "min_quality": {"gamma": 0.2}, "histogram": [1, 2]}))
        (tmp_path / f"{model}.json").write_text(json.dumps(
            {"model": model, "counts": {"AF": n_af, "MT": 12}, "paper_counts": {"AF": 36, "MT": None},
             "nodes": [[0, 0, 0]]}))
        q.append(str(tmp_path / f"{model}_quality.json"))
        t.append(str(tmp_path / f"{model}.json"))
    out_q, out_c = tmp_path / "out" / "quality.csv", tmp_path / "out" / "counts.csv"
    assert main(["collect-frame", "--quality", *q, "--topology", *t,
                 "--out-quality-csv", str(out_q), "--out-counts-csv", str(out_c)]) == 0
    quality = pd.read_csv(out_q)
    assert list(quality.columns) == ["model", "n_tetrahedra", "min_quality.gamma"]
    assert list(quality["model"]) == ["suspended", "flat"]
    counts = pd.read_csv(out_c).set_index("model")
    assert counts.loc["flat", "AF"] == 30 and counts.loc["flat", "AF_minus_paper"] == -6
    assert counts.loc["suspended", "AF_minus_paper"] == 0 and pd.isna(counts.loc["flat", "paper_MT"])


def test_collect_frame_missing_file_exits_2(tmp_path, capsys):
    code = main(["collect-frame", "--quality", str(tmp_path / "no.json"), "--topology", str(tmp_path / "no.json"),
                 "--out-quality-csv", str(tmp_path / "q.csv"), "--out-counts-csv", str(tmp_path / "c.csv")])
    assert code == 2 and "cannot be read" in capsys.readouterr().err
