"""A load case is one module: a toy case registered in this test alone runs through the config,
the workflow's dry run and a solve, and no module outside `endopipe.job.cases` lists cases."""
import io
import json
import os
import re
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest
import yaml

from endopipe.job import cases as registry
from endopipe.job.cases import CASE_MODULES_ENV, case_names, cases_by_model, load_case, main_load_steps

from conftest import COARSE, REPO, write_frame

TOY_DIR = REPO / "tests" / "data" / "toy_case"
TOY = "toy_uniaxial_stretch"


@pytest.fixture
def toy_case(monkeypatch):
    """The toy case registered for this process (and for the subprocesses it starts)."""
    monkeypatch.syspath_prepend(str(TOY_DIR))
    monkeypatch.setenv(CASE_MODULES_ENV, TOY)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(TOY_DIR), os.environ.get("PYTHONPATH")])))
    yield load_case("flat", "uniaxial_stretch")


def test_the_paper_cases_are_registered_in_their_order():
    assert cases_by_model() == {"suspended": ("compression", "tension"), "adherent": ("compression",),
                                "flat": ("compression", "shear", "biaxial", "wall_shear"),
                                "dome": ("shear", "biaxial", "wall_shear"),
                                "monolayer": ("shear", "biaxial", "shear_stretch")}
    assert main_load_steps() == ("compression", "stretch", "shear", "biaxial", "wall_shear", "shear_stretch")
    assert [n.run for n in registry.run_inputs("dome", "shear")] == [("flat", "shear", "hybrid")]
    assert all(not registry.run_inputs(m, c) for m, cs in cases_by_model().items() for c in cs
               if (m, c) != ("dome", "shear"))


def test_the_toy_case_registers_with_its_keys_and_checks(toy_case):
    from endopipe.config import ConfigError, load_config, load_schema

    assert cases_by_model()["flat"] == ("compression", "shear", "biaxial", "wall_shear", "uniaxial_stretch")
    assert "uniaxial_stretch" in case_names() and "uniaxial_stretch" in main_load_steps()
    keys = load_schema()["properties"]["cases"]["properties"]["flat"]["properties"]["uniaxial_stretch"]["properties"]
    assert list(keys) == ["enabled", "variants", "prestress_increments", "n_increments", "solver", "stretch"]
    assert "default" not in keys["solver"]["properties"]["linear_forcing"]  # a case changes only what it names
    assert keys["variants"]["default"] == ["no_CSK"] and keys["n_increments"]["default"] == 4
    cfg = load_config(REPO / "config" / "ci.yaml")
    assert cfg["cases"]["flat"]["uniaxial_stretch"]["stretch"] == 0.05
    with pytest.raises(ConfigError, match=r"cases\.flat\.uniaxial_stretch\.stretch: 0\.9 -- must be <= 0\.5"):
        load_config(REPO / "config" / "ci.yaml", {"cases.flat.uniaxial_stretch.stretch": 0.9})
    from endopipe.config.targets import is_check_id

    assert is_check_id("stiffening_flat_uniaxial_stretch_no_CSK")


def test_without_the_registration_the_toy_case_is_unknown():
    from endopipe.config import ConfigError, load_config

    assert "uniaxial_stretch" not in case_names()
    with pytest.raises(ConfigError, match="uniaxial_stretch"):
        load_config(REPO / "config" / "ci.yaml", {"cases.flat.uniaxial_stretch.stretch": 0.1})


def test_the_toy_case_dry_runs_through_the_workflow(toy_case):
    """The main tree plans its run; a target of it passes the target checks."""
    run = "results/ci/runs/flat/uniaxial_stretch/no_CSK/status.json"
    res = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", "--dry-run", "--forceall",
                          "--configfile", "config/ci.yaml", "-p"], cwd=REPO, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert run in res.stdout
    assert "--case uniaxial_stretch --variant no_CSK" in res.stdout
    res = subprocess.run([sys.executable, "-m", "snakemake", run, "--cores", "1", "--dry-run", "--forceall",
                          "--configfile", "config/ci.yaml"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert re.search(r"^solve\s+1$", res.stdout, re.M), res.stdout[-2000:]


def test_the_toy_case_solves_on_a_coarse_mesh(toy_case, tmp_path):
    from endopipe.cli import main
    from endopipe.config import dump_config, load_config

    cfg = load_config(REPO / "config" / "ci.yaml", COARSE)
    frame = write_frame("flat", cfg, tmp_path / "frame")
    (tmp_path / "c.yaml").write_text(dump_config(cfg))
    out = tmp_path / "run"
    assert main(["solve", "--config", str(tmp_path / "c.yaml"), "--model", "flat", "--case", "uniaxial_stretch",
                 "--variant", "no_CSK", "--mesh", str(frame / "m.npz"), "--topology", str(frame / "t.json"),
                 "--out-dir", str(out)]) == 0
    assert json.loads((out / "status.json").read_text())["status"] == "converged"
    q = json.loads((out / "summary.json").read_text())["quantities"]
    top, bottom = q["top_force_z_pN"]["value"], q["bottom_force_z_pN"]["value"]
    assert top > 0 and q["top_force_z_pN"]["unit"] == "pN"
    assert abs(top + bottom) <= 1e-6 * top  # no cytoskeleton: the faces' reactions balance
    # the main step is the toy's own: the last point of its curve is the summary's
    assert q["reaction_force_at_max"]["value"] == pytest.approx(top)
    assert q["max_deformation"]["value"] == pytest.approx(cfg["cases"]["flat"]["uniaxial_stretch"]["stretch"])


def test_a_case_that_adds_an_undeclared_quantity_is_refused():
    from endopipe.job.quantities import _case_quantities, Quantities

    spec = load_case("flat", "compression")
    outcome = registry.CaseOutcome([], None, None, {"plate_pulling_force_pN": 1.0, "made_up_pN": 2.0})
    with pytest.raises(ValueError, match="made_up_pN"):
        _case_quantities(Quantities(), spec, type("M", (), {"name": "flat"}), {}, outcome, None)


# --------------------------------------------------------------------------------------------
#: the places that once listed cases by hand (the issue's table): none may name one now
PLACES = ["src/endopipe/names.py", "src/endopipe/cli.py", "src/endopipe/config/studies.py",
          "src/endopipe/config/targets.py", "src/endopipe/config/workflow_targets.py",
          "src/endopipe/config/job_estimates.py", "src/endopipe/config/solve_reads.py",
          "src/endopipe/job/quantities.py", "src/endopipe/job/run.py",
          "Snakefile", *sorted(str(p.relative_to(REPO)) for p in (REPO / "workflow" / "rules").glob("*.smk"))]


def case_literals(text: str) -> list[str]:
    """String literals of Python (or Snakemake) source that name a case: exactly a case name, a
    regex alternation of them, or a model/case path."""
    names = set(case_names())
    found = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type != tokenize.STRING:
            continue
        body = re.sub(r"^[rbuf]*('''|\"\"\"|'|\")|('''|\"\"\"|'|\")$", "", tok.string, flags=re.I)
        alternation = "|" in body and set(body.split("|")) & names
        if (body in names or alternation
                or re.fullmatch(r"(suspended|adherent|flat|dome)/[a-z_]+(/\w+)?", body)):
            found.append(body)
    return found


@pytest.mark.parametrize("place", PLACES)
def test_no_place_outside_the_case_modules_lists_cases(place):
    assert case_literals((REPO / place).read_text()) == []


def test_the_scan_finds_cases_listed_by_hand():
    """The scan above fails on what the places held before the case modules."""
    assert case_literals('CASES = {"flat": ("compression", "shear", "biaxial")}') == ["compression", "shear", "biaxial"]
    assert case_literals('case="compression|tension|shear"') == ["compression|tension|shear"]
    assert case_literals('SHEAR_REFERENCE = {("dome", "shear"): ("flat", "shear", "hybrid")}') == ["shear", "shear"]
    assert case_literals('if case == "biaxial": pass') == ["biaxial"]
    assert case_literals('"""dome/shear reads flat/shear/hybrid."""  # a docstring may say so') == []


def test_the_config_schema_holds_no_case_keys():
    """Each case's keys live in the fragment beside its module, not in the config schema file."""
    schema = yaml.safe_load((REPO / "src" / "endopipe" / "schemas" / "config.schema.yaml").read_text())
    per_model = schema["properties"]["cases"]["properties"]
    assert set(per_model) == set(cases_by_model()) and all(not m["properties"] for m in per_model.values())
    for model, names in cases_by_model().items():
        for case in names:
            fragment = Path(registry.case_module(model, case).__file__).with_name(load_case(model, case).schema_file)
            assert model in yaml.safe_load(fragment.read_text())
