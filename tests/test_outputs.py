"""What a run folder offers a person: the ParaView state series (states.pvd), the fields of the
VTU files (displacement, Cauchy and von Mises stress, reactions, contact forces, named regions),
the progress lines of `endopipe solve`, and the files a failed run leaves (curve.partial.csv,
last_converged.vtu).  Coarse sphere (tests/conftest.py), each solve a few seconds."""
import io
import json
import xml.etree.ElementTree as ET
from contextlib import redirect_stdout

import meshio
import numpy as np
import pandas as pd
import pytest

from endopipe.cli import main
from endopipe.config import load_config
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.fem.newton import SolverError
from endopipe.job.run import CURVE_COLUMNS, run_job
from endopipe.job.vtu import write_state_vtu
from endopipe.names import REGION_IDS

from conftest import COARSE, REPO

CASE = {"compression": 0.2, "n_increments": 4, "prestress_increments": 1,
        "plate_contact": "frictionless"}  # a plate that pushes only: the contact force is normal


def _cfg(**solver):
    cfg = load_config(REPO / "config" / "ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(CASE)
    cfg["solver"].update(solver)
    return cfg


def _series(pvd):
    """[(time, vtu path)] of a ParaView collection file."""
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), pvd.parent / d.get("file")) for d in root.iter("DataSet")]


@pytest.fixture(scope="module")
def solved(coarse_sphere_frame, tmp_path_factory):
    """The coarse no_CSK sphere compressed by 20%, solved by `endopipe solve` (stdout captured)."""
    d = coarse_sphere_frame
    out = tmp_path_factory.mktemp("outputs") / "run"
    sets = [f"mesh.size_factor={COARSE['mesh.size_factor']}", f"mesh.order={COARSE['mesh.order']}",
            *(f"cases.suspended.compression.{k}={v}" for k, v in CASE.items())]
    argv = ["solve", "--config", str(REPO / "config" / "ci.yaml"), "--model", "suspended", "--case", "compression",
            "--variant", "no_CSK", "--mesh", str(d / "m.npz"), "--topology", str(d / "t.json"), "--out-dir", str(out)]
    for s in sets:
        argv += ["--set", s]
    buf = io.StringIO()
    with redirect_stdout(buf):
        status = main(argv)
    assert status == 0
    return out, buf.getvalue()


def test_state_series_has_one_vtu_per_converged_increment(solved):
    out, _ = solved
    curve = pd.read_csv(out / "curve.csv")
    series = _series(out / "states.pvd")
    assert len(series) == len(curve) == 5  # 1 prestress + 4 compression increments
    np.testing.assert_allclose([t for t, _ in series], curve["pseudo_time"], rtol=1e-8)
    files = [f for _, f in series]
    assert all(f.parent == out / "states" and f.is_file() for f in files)
    assert sorted(p.name for p in (out / "states").iterdir()) == sorted(f.name for f in files)  # nothing else
    # the series ends in the final state
    last, final = meshio.read(files[-1]), meshio.read(out / "final.vtu")
    np.testing.assert_array_equal(last.point_data["displacement_um"], final.point_data["displacement_um"])
    assert np.abs(meshio.read(files[0]).point_data["displacement_um"]).max() < 1e-9  # no_CSK: no prestress


def test_state_series_off_writes_none_and_changes_no_result(solved, coarse_sphere_frame, tmp_path):
    out_on, _ = solved
    cfg = _cfg()
    cfg["output"]["state_series"] = False
    d = coarse_sphere_frame
    out = tmp_path / "run"
    run_job("suspended", "compression", "no_CSK", cfg, d / "m.npz", d / "t.json", out)
    assert not (out / "states.pvd").exists() and not (out / "states").exists()
    assert (out / "final.vtu").is_file() and (out / "prestressed.vtu").is_file()
    for name in ("summary.json", "curve.csv", "filaments.csv"):
        assert (out / name).read_bytes() == (out_on / name).read_bytes(), name


def test_endopipe_solve_prints_progress_and_a_summary(solved):
    out, stdout = solved
    lines = stdout.strip().splitlines()
    curve = pd.read_csv(out / "curve.csv")
    increments = [line for line in lines if " increment " in line]
    assert len(increments) == len(curve)
    for line, (_, row) in zip(increments, curve.iterrows()):
        assert f"step {row['step']}" in line and f"load fraction {row['load_fraction']:.4f}" in line
        assert f"{int(row['iterations'])} iterations" in line and line.endswith(" s")
    summary = json.loads((out / "summary.json").read_text())["quantities"]
    assert lines[-1].startswith("suspended/compression/no_CSK: converged in 5 increments, "
                                f"{int(summary['newton_iterations']['value'])} Newton iterations, ")
    assert lines[-1].endswith(f"run folder {out}")


def test_vtu_fields_stresses_reactions_contact_and_regions(solved):
    out, _ = solved
    m = meshio.read(out / "final.vtu")
    assert {"displacement_um", "reaction_force_pN", "contact_force_pN"} <= set(m.point_data)
    assert {"region", "cauchy_stress_Pa", "von_mises_stress_Pa"} <= set(m.cell_data)
    assert {k: int(v[0]) for k, v in m.field_data.items()} == {f"region_{k}": v for k, v in REGION_IDS.items()}
    region = np.concatenate(m.cell_data["region"])
    sigma = np.concatenate(m.cell_data["cauchy_stress_Pa"])
    vm = np.concatenate(m.cell_data["von_mises_stress_Pa"])
    solid = np.isin(region, [1, 2])
    assert sigma.shape == (len(region), 9) and solid.any()
    assert np.isfinite(sigma[solid]).all() and np.isnan(sigma[~solid]).all() and np.isnan(vm[~solid]).all()
    s = sigma[solid].reshape(-1, 3, 3)
    np.testing.assert_allclose(s, s.swapaxes(1, 2), atol=1e-9 * np.abs(s).max())
    dev = s - np.trace(s, axis1=1, axis2=2)[:, None, None] / 3 * np.eye(3)
    np.testing.assert_allclose(vm[solid], np.sqrt(1.5 * (dev**2).sum(axis=(1, 2))), rtol=1e-12)
    # contact: the plates' forces on the nodes they touch add up to the curve's plate forces
    curve = pd.read_csv(out / "curve.csv").iloc[-1]
    contact, reaction = m.point_data["contact_force_pN"], m.point_data["reaction_force_pN"]
    z0 = m.points[:, 2]
    touching = np.abs(contact).sum(axis=1) > 0
    assert touching.sum() >= 2 and np.all(contact[:, :2] == 0.0)  # frictionless: normal force only
    assert -contact[z0 > 0, 2].sum() == pytest.approx(curve["force_pN"], rel=1e-9)
    assert contact[z0 < 0, 2].sum() == pytest.approx(curve["force_bottom_pN"], rel=1e-9)
    # reactions: at the prescribed DOFs only (plate contacts and the two in-plane supports)
    np.testing.assert_array_equal(reaction[touching, 2], contact[touching, 2])
    assert np.count_nonzero(np.abs(reaction).sum(axis=1)) <= touching.sum() + 2


def test_von_mises_of_a_homogeneous_uniaxial_state_is_the_closed_form(coarse_sphere_frame, tmp_path):
    """Neo-Hookean, F = diag(l, t, t) with t such that sigma_yy = sigma_zz = 0: then
    sigma = G J^(-5/3) dev(F F^T) + K (J - 1) I gives von Mises = sigma_xx = G J^(-5/3) (l^2 - t^2)."""
    from scipy.optimize import brentq

    cfg = _cfg()
    d = coarse_sphere_frame
    model = build_cell_model("suspended", cfg, load_mesh(d / "m.npz"), load_topology(d / "t.json"), "no_CSK")
    l = 1.3
    for name, es in (("cytoplasm", 1), ("nucleus", 2)):
        G = cfg["materials"][name]["shear_modulus_Pa"]
        K = cfg["materials"][name]["bulk_modulus_Pa"]

        def lateral(t):
            J, I1 = l * t * t, l * l + 2 * t * t
            return G * J ** (-5 / 3) * (t * t - I1 / 3) + K * (J - 1)

        t = brentq(lateral, 0.5, 1.0)
        J = l * t * t
        expected = G * J ** (-5 / 3) * (l * l - t * t)
        st = model.state0.copy()
        st.u_um = st.x0_um @ (np.diag([l, t, t]) - np.eye(3)).T
        m = meshio.read(write_state_vtu(tmp_path / "uniaxial.vtu", model, st))
        region = np.concatenate(m.cell_data["region"])
        vm = np.concatenate(m.cell_data["von_mises_stress_Pa"])[region == es]
        sigma = np.concatenate(m.cell_data["cauchy_stress_Pa"])[region == es]
        assert vm.size and expected > 100.0
        np.testing.assert_allclose(vm, expected, rtol=1e-9)
        np.testing.assert_allclose(sigma[:, 0], expected, rtol=1e-9)  # sigma_xx: uniaxial
        np.testing.assert_allclose(sigma[:, 1:], 0.0, atol=1e-9 * expected)


def _fail_after(monkeypatch, n_increments: int):
    """Make every Newton increment after the first `n_increments` fail (the solver then cuts back
    until the increment is too small and raises SolverError with the last converged state)."""
    from endopipe.fem import newton

    real, calls = newton._solve_increment, []

    def solve_increment(*args, **kwargs):
        if len(calls) >= n_increments:
            return newton.IncrementOutcome(ok=False, reason="failure injected by the test")
        outcome = real(*args, **kwargs)
        if outcome.ok:
            calls.append(1)
        return outcome

    monkeypatch.setattr(newton, "_solve_increment", solve_increment)


@pytest.mark.parametrize("variant, converged", [("hybrid", 0), ("no_CSK", 3)])
def test_failed_run_writes_the_partial_curve_and_the_last_converged_state(coarse_sphere_frame, tmp_path, monkeypatch,
                                                                          variant, converged):
    """hybrid with one Newton iteration per increment fails in its first prestress increment (no
    increment converged); no_CSK fails after the prestress and two compression increments."""
    d = coarse_sphere_frame
    out = tmp_path / "run"
    if converged:
        _fail_after(monkeypatch, converged)
    cfg = _cfg() if converged else _cfg(max_iterations=1)
    with pytest.raises(SolverError) as err:
        run_job("suspended", "compression", variant, cfg, d / "m.npz", d / "t.json", out)
    message = str(err.value)
    assert "kept in the error" not in message
    partial = out / "curve.partial.csv"
    assert str(partial) in message and str(out / "last_converged.vtu") in message
    curve = pd.read_csv(partial)
    assert len(curve) == converged and set(CURVE_COLUMNS) <= set(curve.columns)
    m = meshio.read(out / "last_converged.vtu")
    u = m.point_data["displacement_um"]
    if converged:  # the state of the last converged increment, the end of the series
        series = _series(out / "states.pvd")
        assert len(series) == converged and curve["step"].iloc[-1] == "compression"
        assert np.abs(u).max() > 0.05  # compressed
        np.testing.assert_array_equal(u, meshio.read(series[-1][1]).point_data["displacement_um"])
        np.testing.assert_array_equal(m.point_data["contact_force_pN"],
                                      meshio.read(series[-1][1]).point_data["contact_force_pN"])
    else:
        assert "no increment converged" in message and not (out / "states.pvd").exists()
        np.testing.assert_array_equal(u, 0.0)
    assert json.loads((out / "status.json").read_text())["status"] == "failed"
    assert not (out / "summary.json").exists()
