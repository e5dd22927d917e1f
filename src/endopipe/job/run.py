"""One simulation job: (model, case, variant) -> results/runs/{model}/{case}/{variant}/.

Writes, in this order: `solver.log` (streamed), after every converged increment
`curve.partial.csv` (rewritten) and, unless `output.state_series` is false, that state as
`states/increment_NNNN.vtu` with `states.pvd` (the ParaView time series, rewritten), then on
success `prestressed.vtu`, `final.vtu`, `filaments.csv`, `curve.csv` (and `curve.partial.csv`
removed), `summary.json`, and last `status.json`.  Every file is written to a temporary name and
renamed, so an interrupted job never leaves a file that looks complete.  A failed solve keeps
`curve.partial.csv` (the header only when no increment converged), writes the last converged
state as `last_converged.vtu` (the undeformed state when none converged) and no `summary.json`,
and `status.json` says "failed" with the model, case, variant, step, load fraction and residual.
`status.json` is the job's declared output: it exists only once the job has ended either way.
Wall times live in `status.json` (and results/run_status.csv), never in `summary.json`, so the
same config gives bitwise-identical `summary.csv` files.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe import __version__
from endopipe.atomic import write_csv, write_text
from endopipe.results.experimental import MAIN_LOAD_STEPS
from endopipe.job.loadcases import run_case, top_face_area_um2
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.fem.newton import SolverError, SolverOptions


def solver_options(cfg: dict, log, model=None) -> SolverOptions:
    """Newton options from cfg["solver"]; with `model`, also the pseudo-viscous stabilisation of
    its floating MT-network nodes (solver.mt_stabilization_pN_per_um), as every job runs."""
    s = cfg["solver"]
    options = SolverOptions(rtol=s["residual_rtol"], utol=s["increment_rtol"], max_iterations=s["max_iterations"],
                            linear_solver=s["linear_solver"], log=log,
                            contact_releases_per_increment=s["contact_releases_per_increment"],
                            contact_pass_rtol=s["contact_pass_rtol"])
    if model is not None and s["mt_stabilization_pN_per_um"] > 0 and model.floating_translation_dofs().size:
        options.stabilization = (model.floating_translation_dofs(), s["mt_stabilization_pN_per_um"])
    return options


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


#: the job's cost profile in status.json and run_status.csv, summed over the converged increments
#: of the recorded steps (their cut-back attempts included; the flat shear's force-controlled
#: rerun is not recorded): Newton iterations, active-set passes, cut-backs, factorisations and
#: the seconds in assembly and in linear solves (the rest of wall_time_s is everything else)
COST_KEYS = ("newton_iterations", "active_set_passes", "cutbacks", "factorisations", "assembly_s", "linear_solve_s")
RECORD_KEYS = {"newton_iterations": "iterations", "cutbacks": "cutbacks_before"}  # names in the solver's records

#: columns of the curve files that every case has (a curve without rows still has them)
CURVE_COLUMNS = ["step", "pseudo_time", "load_fraction", "iterations", "stabilization_force_max_pN",
                 "deformation_1", "force_pN"]
STATES_DIR = "states"  # the state series: states.pvd beside it, one increment_NNNN.vtu per increment


def run_job(model_name: str, case: str, variant: str, cfg: dict, mesh_npz, topology_json, out_dir,
            shear_reference_json=None, progress=None) -> dict:
    """Run one job and write its outputs; returns the summary dict.  Raises on failure.

    progress: optional callable(dict) called after every converged increment with `increment`
    (1, 2, ... over the job), `step`, `load_fraction`, `iterations` and `elapsed_s` (wall time
    since the job started).
    """
    from endopipe.job import post
    from endopipe.job.vtu import write_pvd, write_state_vtu

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("status.json", "summary.json", "curve.csv", "curve.partial.csv", "states.pvd",
                  "last_converged.vtu"):
        (out / stale).unlink(missing_ok=True)
    for half_written in out.glob("*.tmp"):  # left by a job killed while writing
        half_written.unlink()
    states_dir = out / STATES_DIR
    if states_dir.is_dir():  # an earlier run's series
        for old in [*states_dir.glob("increment_*.vtu"), *states_dir.glob(".*.part")]:
            old.unlink()
    state_series = bool(cfg.get("output", {}).get("state_series", True))
    log_file = open(out / "solver.log", "w", buffering=1)
    t0 = time.perf_counter()

    def log(msg: str):
        log_file.write(f"[{time.perf_counter() - t0:8.2f} s] {msg}\n")

    log(f"endopipe {__version__}: {model_name}/{case}/{variant}")
    rows_seen = []
    cost = dict.fromkeys(("increments", *COST_KEYS), 0)  # summed over the recorded increments
    series = []  # (pseudo time, vtu path) of the state series
    series_time = [0.0]  # wall time spent writing it (s)

    def fail(message: str, step: str, load_fraction: float, residual: float, result=None):
        """Record the failure (status.json, the log) and raise it as a SolverError."""
        log(f"FAILED: {message}")
        log_file.close()
        message = f"{model_name}/{case}/{variant}: {message}"
        write_status(out, model_name, case, variant, "failed", wall_time_s=time.perf_counter() - t0, step=step,
                     load_fraction=load_fraction, last_residual_pN=residual, message=message,
                     newton_iterations=sum(int(r["iterations"]) for r in rows_seen))
        return SolverError(message, step, load_fraction, residual, result)

    try:
        model = build_cell_model(model_name, cfg, load_mesh(mesh_npz), load_topology(topology_json), variant)
    except ValueError as exc:  # e.g. an inverted element in the mesh: the run fails before any step
        raise fail(f"the model could not be built (step 'setup', load fraction 0): {exc}", "setup", 0.0,
                   float("nan")) from exc
    log(f"{model.dofmap.n_nodes} nodes ({model.dofmap.n_rot} with rotations), {model.dofmap.n_dofs} DOFs; element sets: "
        + ", ".join(f"{es.name} ({len(es.dofs)})" for es in model.element_sets))
    shear_force = None
    if shear_reference_json is not None:
        shear_force = _reference_shear_force_pN(Path(shear_reference_json))
        if shear_force is None:
            raise fail(f"the reference run {Path(shear_reference_json).parent} failed, so the shear force to apply "
                       "is not known (step 'setup', load fraction 0); fix that run first", "setup", 0.0, float("nan"))

    def on_increment(row, rec, state, result):
        rows_seen.append(row)
        for key in COST_KEYS:
            cost[key] += rec.get(RECORD_KEYS.get(key, key), 0)
        cost["increments"] += 1
        write_csv(out / "curve.partial.csv", _curve_frame(rows_seen))
        if state_series:
            t_write = time.perf_counter()
            vtu = write_state_vtu(states_dir / f"increment_{len(rows_seen):04d}.vtu", model, state, result.load,
                                  result=result)
            series.append((row["time"], vtu))
            write_pvd(out / "states.pvd", series)
            series_time[0] += time.perf_counter() - t_write
        if progress is not None:
            progress({"increment": len(rows_seen), "step": row["step"], "load_fraction": row["load_fraction"],
                      "iterations": int(row["iterations"]), "elapsed_s": time.perf_counter() - t0})

    options = solver_options(cfg, log, model)
    try:
        outcome = run_case(model, case, cfg, options, on_increment, shear_total_force_pN=shear_force)
    except SolverError as err:
        raise fail(_failure_outputs(out, model, err, rows_seen, log), err.step, err.load_fraction, err.residual,
                   err.result) from err

    pre, res = outcome.prestressed, outcome.result
    write_state_vtu(out / "prestressed.vtu", model, pre.state, pre.load, result=pre)
    write_state_vtu(out / "final.vtu", model, res.state, res.load, result=res)
    filaments = post.filament_table(model, res.state, res.load)
    write_csv(out / "filaments.csv", filaments)

    quantities = {}

    def put(name, value, unit, note=""):
        quantities[name] = {"value": (float(value) if value is not None and np.isscalar(value) else value),
                            "unit": unit, **({"note": note} if note else {})}

    curve = _curve_frame(outcome.curve)
    raw = pd.DataFrame(outcome.curve)
    main_rows = raw[raw["step"].isin(MAIN_LOAD_STEPS)]
    last = main_rows.iloc[-1] if len(main_rows) else raw.iloc[-1]
    put("max_deformation", last["deformation"], "1", outcome.summary.get("deformation_measure", ""))
    put("reaction_force_at_max", last["force_pN"], "pN")
    ns = post.nucleus_strains(model, res.state)
    for key in ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01"):
        if key in ns:
            put(key, ns[key], "1", "principal logarithmic strain")
    if case == "shear":
        cs = post.cytoplasm_shear_strain(model, res.state, plane=(0, 2))
        for key, value in cs.items():
            if np.isscalar(value):
                put(key, value, "1", "engineering shear strain (angle change) in the x-z plane of the load")
    for key, value in outcome.summary.items():
        if isinstance(value, (int, float)):
            put(key, value, "pN" if key.endswith("_pN") else ("um" if key.endswith("_um") else "1"))
    if case == "tension":
        l0 = outcome.summary["reference_length_L0_um"]
        radius = 0.5 * cfg["geometry"]["suspended"]["cell_diameter_um"]
        area = np.pi * radius**2
        strain = float(last["deformation"])
        put("reference_area_um2", area, "um^2", "largest undeformed cross-section pi R^2")
        put("meshed_cross_section_area_um2", post.cross_section_area_um2(model, axis=2), "um^2",
            "the meshed cell's undeformed section normal to the pull axis through the centre (the paper's a)")
        put("secant_modulus", last["force_pN"] / area / strain, "Pa", "sigma / eps with sigma = f / a at the last step")
        put("reference_length_L0_um", l0, "um")
    if case == "shear":
        area = top_face_area_um2(model)
        put("top_area_um2", area, "um^2")
        put("shear_stress", quantities["shear_force_pN"]["value"] / area if "shear_force_pN" in quantities else np.nan, "Pa")
    # prestressed state (issue: how much the prestrain alone moves the cell)
    put("prestress_cell_volume_change", post.cell_volume_um3(model, pre.state) / post.cell_volume_um3(model, model.state0) - 1.0, "1")
    put("prestress_cell_height_change_um", post.cell_height_um(model, pre.state) - post.cell_height_um(model, model.state0), "um")
    fa_u = post.fa_displacements_um(model, pre.state)
    if fa_u.size:
        put("prestress_fa_displacement_max_um", fa_u.max(), "um")
        put("prestress_fa_displacement_mean_um", fa_u.mean(), "um")
    pre_fil = post.filament_table(model, pre.state, pre.load)
    for fam in ("AF", "AB"):
        sub = pre_fil[pre_fil["family"] == fam]
        if len(sub):
            put(f"prestress_{fam}_strain_mean", sub["strain"].mean(), "1", "engineering strain against the meshed length")
            put(f"prestress_{fam}_force_mean_pN", sub["force_pN"].mean(), "pN")
    for key, value in post.prestress_network_summary(model, pre_fil).items():
        put(key, value, "pN" if key.endswith("_pN") else "1")
    if model.topology is not None:
        put("fa_bonded_count", post.fa_bonded_count(model, res), "1", "focal adhesions tied to a pipette, plate or face at the end")
    for fam, sub in filaments.groupby("family"):
        if fam != "MT":
            put(f"{fam}_slack_count", int(sub["slack"].sum()), "1")
            put(f"{fam}_max_force_pN", sub["force_pN"].max(), "pN")
        else:
            put("MT_max_axial_force_pN", sub["axial_force_pN"].abs().max(), "pN")
            put("MT_max_bending_moment_pN_um", np.nanmax(sub[["bending_moment_a_pN_um", "bending_moment_b_pN_um"]].to_numpy()), "pN um")
    put("stabilization_force_max_pN", max(r["stabilization_force_max_pN"] for r in outcome.curve), "pN",
        "largest pseudo-viscous force on the MT network nodes and the sphere's top pole over all increments (solver.mt_stabilization_pN_per_um, solver.sphere_tilt_stabilization_pN_per_um)")
    n_iter = sum(int(r["iterations"]) for r in outcome.curve)
    wall = time.perf_counter() - t0
    put("newton_iterations", n_iter, "1")
    put("increments", len(outcome.curve), "1")
    summary = {"model": model_name, "case": case, "variant": variant, "endopipe_version": __version__,
               "n_dofs": model.dofmap.n_dofs, "quantities": quantities}
    write_csv(out / "curve.csv", curve)
    (out / "curve.partial.csv").unlink(missing_ok=True)
    if state_series:
        log(f"state series: {len(series)} files in {STATES_DIR}/ (states.pvd), written in {series_time[0]:.2f} s")
    cost["other_s"] = wall - cost["assembly_s"] - cost["linear_solve_s"]
    log("cost: " + ", ".join(f"{k} {v:.1f}" if isinstance(v, float) else f"{k} {v}" for k, v in cost.items()))
    log(f"done in {wall:.1f} s, {n_iter} Newton iterations")
    log_file.close()
    write_text(out / "summary.json", json.dumps(summary, indent=2, default=_json_default))
    write_status(out, model_name, case, variant, "converged", wall_time_s=wall, newton_iterations=n_iter,
                 n_dofs=model.dofmap.n_dofs, cost=cost)
    return summary


def _failure_outputs(out: Path, model, err: SolverError, rows_seen: list, log) -> str:
    """After a failed solve: make sure `curve.partial.csv` exists (the header only when no
    increment converged) and write the last converged state to `last_converged.vtu`; returns
    the failure message naming both."""
    from endopipe.job.vtu import write_state_vtu

    partial = out / "curve.partial.csv"
    if not rows_seen:
        write_csv(partial, pd.DataFrame(columns=CURVE_COLUMNS))
    n = len(rows_seen)
    message = (f"{err} Partial curve ({n} converged increment{'s' if n != 1 else ''}"
               f"{', header only' if not n else ''}): {partial}.")
    result = err.result
    if result is not None:
        try:
            vtu = write_state_vtu(out / "last_converged.vtu", model, result.state, result.load, result=result)
        except Exception as exc:  # the failure record matters more than the picture of it
            log(f"last_converged.vtu not written: {type(exc).__name__}: {exc}")
        else:
            what = "the undeformed state, as no increment converged" if not n else "the last converged increment"
            message += f" State for ParaView ({what}): {vtu}."
    return message


def write_status(out_dir, model: str, case: str, variant: str, status: str, **fields):
    """The job's last file: status.json with "converged" or "failed" and the job's figures."""
    record = {"model": model, "case": case, "variant": variant, "status": status, **fields}
    write_text(Path(out_dir) / "status.json", json.dumps(record, indent=2, default=_json_default))


def _reference_shear_force_pN(status_or_summary: Path) -> float | None:
    """The flat model's shear force from its run folder (status.json or summary.json given);
    None when that run failed."""
    run_dir = status_or_summary.parent
    status = run_dir / "status.json"
    if status.exists() and json.loads(status.read_text())["status"] != "converged":
        return None
    summary = json.loads((run_dir / "summary.json").read_text())
    return summary["quantities"]["shear_force_pN"]["value"]


def _curve_frame(rows) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    return df.rename(columns={"time": "pseudo_time", "deformation": "deformation_1"})


def collect_summaries(status_paths, out_csv, out_status_csv=None):
    """Tidy table of every run (results/summary.csv): model, case, variant, quantity, value, unit.

    `status_paths` are the runs' status.json (or summary.json) files.  Every run gets a row
    `converged` (1 or 0), so a failed run is listed, not dropped; its other quantities are
    absent.  `force_ratio_to_hybrid` = reaction_force_at_max / the hybrid run's of the same
    model and case.  `out_status_csv` (results/run_status.csv) gets one row per run with its
    status, wall time, Newton iterations and, for a failure, the step, load fraction and message.
    """
    rows, statuses = [], []
    for p in status_paths:
        run_dir = Path(p).parent
        status_file = run_dir / "status.json"
        status = (json.loads(status_file.read_text()) if status_file.exists()
                  else {**_run_key(json.loads((run_dir / "summary.json").read_text())), "status": "converged"})
        statuses.append({"run_dir": str(run_dir), **status})
        key = _run_key(status)
        converged = status["status"] == "converged"
        rows.append({**key, "quantity": "converged", "value": 1.0 if converged else 0.0, "unit": "1"})
        if converged:
            s = json.loads((run_dir / "summary.json").read_text())
            for q, v in s["quantities"].items():
                rows.append({**key, "quantity": q, "value": v["value"], "unit": v["unit"]})
    df = pd.DataFrame(rows, columns=["model", "case", "variant", "quantity", "value", "unit"])
    hybrid = df[(df.variant == "hybrid") & (df.quantity == "reaction_force_at_max")].set_index(["model", "case"])["value"]
    extra = []
    for (m, c, v), grp in df[df.quantity == "reaction_force_at_max"].groupby(["model", "case", "variant"]):
        if (m, c) in hybrid.index and hybrid[(m, c)] != 0:
            extra.append({"model": m, "case": c, "variant": v, "quantity": "force_ratio_to_hybrid",
                          "value": float(grp["value"].iloc[0] / hybrid[(m, c)]), "unit": "1"})
    df = pd.concat([df, pd.DataFrame(extra, columns=df.columns)], ignore_index=True)
    df = df.sort_values(["model", "case", "variant", "quantity"], kind="stable").reset_index(drop=True)
    write_csv(Path(out_csv), df)
    if out_status_csv is not None:
        cost_cols = [k for k in ("increments", *COST_KEYS, "other_s") if k != "newton_iterations"]  # that one is top-level
        cols = ["model", "case", "variant", "status", "wall_time_s", "newton_iterations", *cost_cols, "n_dofs", "step",
                "load_fraction", "message", "run_dir"]
        for record in statuses:  # the cost profile of a converged run, flat
            record.update({k: record.get("cost", {}).get(k) for k in cost_cols})
        table = pd.DataFrame(statuses)
        write_csv(Path(out_status_csv), table.reindex(columns=cols).sort_values(["model", "case", "variant"]))
    return df


def _run_key(record: dict) -> dict:
    return {"model": record["model"], "case": record["case"], "variant": record["variant"]}
