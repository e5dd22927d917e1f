"""Failed solves are loud and leave nothing that looks complete (injected faults).

Two faults: a load no cell survives (98% compression of the sphere: elements invert near the
plates) and an element inverted on purpose in the mesh.  Each fails the job with a message
naming the model, case, variant, step and load fraction; writes no summary.json; keeps the
curve up to the last converged increment as curve.partial.csv; and the aggregate lists the run
with converged = 0.
"""
import json

import numpy as np
import pandas as pd
import pytest

from endopipe.cli import main
from endopipe.config import load_config
from endopipe.fem.newton import SolverError
from endopipe.job.run import run_job
from endopipe.results.collect import collect_summaries

from conftest import COARSE


@pytest.fixture(scope="module")
def sphere(coarse_sphere_frame):
    cfg = load_config("config/ci.yaml", COARSE)
    # frictionless plates: between bonded ones (the default) the coarse continuum survives 98%
    cfg["cases"]["suspended"]["compression"].update(compression=0.98, n_increments=4, prestress_increments=1,
                                                     plate_contact="frictionless")
    return cfg, coarse_sphere_frame


def test_a_load_no_cell_survives_fails_loudly_with_a_partial_curve(sphere):
    cfg, d = sphere
    out = d / "crushed"
    with pytest.raises(SolverError) as err:
        run_job("suspended", "compression", "no_CSK", cfg, d / "m.npz", d / "t.json", out)
    text = str(err.value)
    assert "suspended/compression/no_CSK" in text and "'compression'" in text and "load fraction" in text
    assert not (out / "summary.json").exists() and not (out / "curve.csv").exists()
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "failed" and status["step"] == "compression"
    assert 0.5 < status["load_fraction"] < 1.0
    partial = pd.read_csv(out / "curve.partial.csv")
    main_rows = partial[partial["step"] == "compression"]
    # every converged increment up to the failure: deformations rise to below the target 0.98
    assert len(main_rows) >= 3 and np.all(np.diff(main_rows["deformation_1"]) > 0)
    assert 0.5 < main_rows["deformation_1"].iloc[-1] < 0.98
    table = collect_summaries([out / "status.json"], d / "summary.csv", d / "run_status.csv")
    assert table.to_dict("records") == [{"model": "suspended", "case": "compression", "variant": "no_CSK",
                                         "quantity": "converged", "value": 0.0, "unit": "1"}]
    listed = pd.read_csv(d / "run_status.csv")
    assert listed["status"].tolist() == ["failed"] and "load fraction" in listed["message"].iloc[0]


def test_an_inverted_element_fails_the_run_before_any_step(sphere, tmp_path, capsys):
    cfg, d = sphere
    mesh = dict(np.load(d / "m.npz"))
    mesh["tets"] = mesh["tets"].copy()
    mesh["tets"][5, [0, 1]] = mesh["tets"][5, [1, 0]]  # negative orientation
    np.savez(tmp_path / "inverted.npz", **mesh)
    config = tmp_path / "c.yaml"
    config.write_text("mesh: {size_factor: 4.0, order: 1}\n")
    args = ["solve", "--config", str(config), "--model", "suspended", "--case", "compression", "--variant", "no_CSK",
            "--mesh", str(tmp_path / "inverted.npz"), "--topology", str(d / "t.json"), "--out-dir", str(tmp_path / "run")]
    assert main(args) == 1  # a failed solve fails the command ...
    err = capsys.readouterr().err
    assert "suspended/compression/no_CSK" in err and "det J0 <= 0" in err and "step 'setup'" in err
    status = json.loads((tmp_path / "run" / "status.json").read_text())
    assert status["status"] == "failed" and status["step"] == "setup" and status["load_fraction"] == 0.0
    assert not (tmp_path / "run" / "summary.json").exists()
    assert main(args + ["--record-failure"]) == 0  # ... unless the workflow asks to record it and go on
    assert json.loads((tmp_path / "run" / "status.json").read_text())["status"] == "failed"


def test_a_dome_whose_flat_reference_failed_is_recorded_as_failed(sphere, tmp_path):
    cfg, d = sphere
    ref = tmp_path / "flat_run"
    ref.mkdir()
    (ref / "status.json").write_text(json.dumps({"model": "flat", "case": "shear", "variant": "hybrid",
                                                 "status": "failed", "message": "boom"}))
    with pytest.raises(SolverError, match="input run .* failed"):
        # the mesh is the sphere's: the reference is checked before any dome geometry is needed
        run_job("dome", "shear", "no_CSK", cfg, d / "m.npz", d / "t.json", tmp_path / "dome",
                input_runs={"shear_reference": ref / "status.json"})
    status = json.loads((tmp_path / "dome" / "status.json").read_text())
    assert status["status"] == "failed" and status["step"] == "setup"
