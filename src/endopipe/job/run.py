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
from endopipe.config.solve_reads import with_case_solver
from endopipe.job.cases import run_case, run_inputs
from endopipe.job.checkpoint import RunCheckpoint, checkpointing, fingerprint
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.job.quantities import run_quantities
from endopipe.fem.newton import SolverError
from endopipe.fem.steps import SolverOptions
from endopipe.scheduler import SchedulerSignals, TimeLimitReached


def solver_options(cfg: dict, log, model=None) -> SolverOptions:
    """Newton options from cfg["solver"]; with `model`, also the pseudo-viscous stabilisation of
    its floating MT-network nodes (solver.mt_stabilization_pN_per_um), as every job runs."""
    s = cfg["solver"]
    options = SolverOptions(rtol=s["residual_rtol"], utol=s["increment_rtol"], max_iterations=s["max_iterations"],
                            easy_iterations=s["easy_iterations"], hard_iterations=s["hard_iterations"],
                            growth=s["increment_growth"], max_increment_factor=s["max_increment_factor"],
                            grow_after_bonding=s["grow_after_bonding"],
                            linear_solver=s["linear_solver"], log=log,
                            contact_releases_per_increment=s["contact_releases_per_increment"],
                            contact_pass_rtol=s["contact_pass_rtol"], contact_update=s["contact_update"],
                            contact_update_on_cycle=s["contact_update_on_cycle"],
                            contact_update_rtol=s["contact_update_rtol"],
                            contact_update_max_in_newton=s["contact_update_max_in_newton"],
                            contact_status_rounds=s["contact_status_rounds"],
                            predictor=s["predictor"], contact=s["contact"], linear_forcing=s["linear_forcing"],
                            correction_estimate=s["correction_estimate"],
                            contact_penalty_factor=s["contact_penalty_factor"],
                            contact_penalty_smoothing_um=s["contact_penalty_smoothing_um"],
                            contact_penetration_tol_um=s["contact_penetration_tol_um"])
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
#: rerun is not recorded): Newton iterations, active-set passes, contact-set changes made inside
#: Newton (solver.contact_update: in_newton), cut-backs, factorisations, the matrices the
#: single-precision solver factorised again in double precision (solver.linear_solver:
#: pardiso-single) and the seconds in assembly and in linear solves (the rest of wall_time_s is
#: everything else)
COST_KEYS = ("newton_iterations", "active_set_passes", "contact_updates_in_newton", "cutbacks", "factorisations",
             "double_fallbacks", "assembly_s", "linear_solve_s")
RECORD_KEYS = {"newton_iterations": "iterations", "cutbacks": "cutbacks_before"}  # names in the solver's records

#: columns of the curve files that every case has (a curve without rows still has them)
CURVE_COLUMNS = ["step", "pseudo_time", "load_fraction", "iterations", "stabilization_force_max_pN",
                 "deformation_1", "force_pN"]
STATES_DIR = "states"  # the state series: states.pvd beside it, one increment_NNNN.vtu per increment


def run_job(model_name: str, case: str, variant: str, cfg: dict, mesh_npz, topology_json, out_dir,
            input_runs: dict | None = None, progress=None) -> dict:
    """Run one job and write its outputs; returns the summary dict.  Raises on failure.

    input_runs: {name: status.json or summary.json of the run} for each run the case reads
    (`endopipe.job.cases.run_inputs`: dome/shear reads flat/shear/hybrid's shear force).

    progress: optional callable(dict) called after every converged increment with `increment`
    (1, 2, ... over the job), `step`, `load_fraction`, `iterations` and `elapsed_s` (wall time
    since the job started).
    """
    cfg = with_case_solver(cfg, model_name, case)  # the case's own solver keys, for every part of the job
    out = _fresh_output_dir(out_dir)
    log_file = open(out / "solver.log", "w", buffering=1)
    t0 = time.perf_counter()

    def log(msg: str):
        log_file.write(f"[{time.perf_counter() - t0:8.2f} s] {msg}\n")

    log(f"endopipe {__version__}: {model_name}/{case}/{variant}")
    signals = SchedulerSignals(log)  # a SLURM job's SIGTERM and time-limit warning (endopipe.scheduler)
    recorder = _IncrementRecorder(out, bool(cfg.get("output", {}).get("state_series", True)), progress, t0)

    def fail(message: str, step: str, load_fraction: float, residual: float, result=None):
        """Record the failure (status.json, the log) and raise it as a SolverError."""
        log(f"FAILED: {message}")
        log_file.close()
        message = f"{model_name}/{case}/{variant}: {message}"
        write_status(out, model_name, case, variant, "failed", wall_time_s=time.perf_counter() - t0, step=step,
                     load_fraction=load_fraction, last_residual_pN=residual, message=message,
                     newton_iterations=sum(int(r["iterations"]) for r in recorder.rows))
        return SolverError(message, step, load_fraction, residual, result)

    # the runs the case reads, before any work
    inputs = {}
    for need in run_inputs(model_name, case):
        if need.name not in (input_runs or {}):
            raise ValueError(f"{model_name}/{case} reads {'/'.join(need.run)} ({need.description}): "
                             f"give input_runs={{{need.name!r}: <its status.json>}}")
        path = Path(input_runs[need.name])
        inputs[need.name] = _input_run_quantity(path, need.quantity)
        if inputs[need.name] is None:
            raise fail(f"the input run {path.parent} failed, so {need.description} is not known (step 'setup', "
                       "load fraction 0); fix that run first", "setup", 0.0, float("nan"))
    try:
        model = build_cell_model(model_name, cfg, load_mesh(mesh_npz), load_topology(topology_json), variant)
    except ValueError as exc:  # e.g. an inverted element in the mesh: the run fails before any step
        raise fail(f"the model could not be built (step 'setup', load fraction 0): {exc}", "setup", 0.0,
                   float("nan")) from exc
    recorder.model = model
    log(f"{model.dofmap.n_nodes} nodes ({model.dofmap.n_rot} with rotations), {model.dofmap.n_dofs} DOFs; element sets: "
        + ", ".join(f"{es.name} ({len(es.dofs)})" for es in model.element_sets))
    # a run killed mid-solve goes on from its last converged increment (endopipe.job.checkpoint)
    run_checkpoint = RunCheckpoint(out, fingerprint(model_name, case, variant, cfg, mesh_npz, topology_json,
                                                    __version__), log)
    try:
        with signals.solving(), checkpointing(run_checkpoint):
            outcome = run_case(model, case, cfg, solver_options(cfg, log, model), recorder.on_increment,
                               inputs=inputs)
    except SolverError as err:
        run_checkpoint.remove()
        raise fail(_failure_outputs(out, model, err, recorder.rows, log), err.step, err.load_fraction, err.residual,
                   err.result) from err
    except TimeLimitReached as err:  # the warning may have come while an increment's files were written
        for half_written in out.rglob("*.tmp"):
            half_written.unlink()
        last = recorder.rows[-1] if recorder.rows else {"step": "prestress", "load_fraction": 0.0}
        stop = SolverError(str(err), last["step"], last["load_fraction"], float("nan"), None)
        raise fail(_failure_outputs(out, model, stop, recorder.rows, log), stop.step, stop.load_fraction,
                   stop.residual) from err

    if run_checkpoint.resumed_increments:
        log(f"resumed: {run_checkpoint.resumed_increments} converged increments taken from the checkpoint")
    quantities = _write_results(out, model, case, cfg, outcome)
    n_iter = int(quantities["newton_iterations"]["value"])
    wall = time.perf_counter() - t0
    summary = {"model": model_name, "case": case, "variant": variant, "endopipe_version": __version__,
               "n_dofs": model.dofmap.n_dofs, "quantities": quantities}
    if recorder.state_series:
        log(f"state series: {len(recorder.series)} files in {STATES_DIR}/ (states.pvd), written in "
            f"{recorder.series_write_s:.2f} s")
    cost = recorder.cost
    cost["other_s"] = wall - cost["assembly_s"] - cost["linear_solve_s"]
    log("cost: " + ", ".join(f"{k} {v:.1f}" if isinstance(v, float) else f"{k} {v}" for k, v in cost.items()))
    log(f"done in {wall:.1f} s, {n_iter} Newton iterations")
    log_file.close()
    write_text(out / "summary.json", json.dumps(summary, indent=2, default=_json_default))
    write_status(out, model_name, case, variant, "converged", wall_time_s=wall, newton_iterations=n_iter,
                 n_dofs=model.dofmap.n_dofs, cost=cost)
    run_checkpoint.remove()
    return summary


def _fresh_output_dir(out_dir) -> Path:
    """The run folder, emptied of an earlier run's declared outputs and half-written files."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("status.json", "summary.json", "curve.csv", "curve.partial.csv", "states.pvd",
                  "last_converged.vtu"):
        (out / stale).unlink(missing_ok=True)
    for half_written in out.glob("*.tmp"):  # left by a job killed while writing
        half_written.unlink()
    states_dir = out / STATES_DIR
    if states_dir.is_dir():  # an earlier run's series
        for old in [*states_dir.glob("increment_*.vtu"), *states_dir.glob("*.tmp")]:
            old.unlink()
    return out


class _IncrementRecorder:
    """What a run keeps of every converged increment: the curve rows (`curve.partial.csv`),
    the cost profile, the state series (`states/`, `states.pvd`) and the progress callback."""

    def __init__(self, out: Path, state_series: bool, progress, t0: float):
        self.out, self.state_series, self.progress, self.t0 = out, state_series, progress, t0
        self.model = None
        self.rows: list = []
        self.cost = dict.fromkeys(("increments", *COST_KEYS), 0)  # summed over the recorded increments
        self.series: list = []  # (pseudo time, vtu path) of the state series
        self.series_write_s = 0.0  # wall time spent writing it

    def on_increment(self, row, rec, state, result):
        from endopipe.job.vtu import write_pvd, write_state_vtu

        self.rows.append(row)
        for key in COST_KEYS:
            self.cost[key] += rec.get(RECORD_KEYS.get(key, key), 0)
        self.cost["increments"] += 1
        write_csv(self.out / "curve.partial.csv", _curve_frame(self.rows))
        if self.state_series:
            t_write = time.perf_counter()
            vtu = write_state_vtu(self.out / STATES_DIR / f"increment_{len(self.rows):04d}.vtu", self.model, state,
                                  result.load, result=result)
            self.series.append((row["time"], vtu))
            write_pvd(self.out / "states.pvd", self.series)
            self.series_write_s += time.perf_counter() - t_write
        if self.progress is not None:
            self.progress({"increment": len(self.rows), "step": row["step"], "load_fraction": row["load_fraction"],
                           "iterations": int(row["iterations"]), "elapsed_s": time.perf_counter() - self.t0})


def _write_results(out: Path, model, case: str, cfg: dict, outcome) -> dict:
    """The converged run's states, filament table and curve; returns its quantities."""
    from endopipe.job import post
    from endopipe.job.vtu import write_state_vtu

    pre, res = outcome.prestressed, outcome.result
    write_state_vtu(out / "prestressed.vtu", model, pre.state, pre.load, result=pre)
    write_state_vtu(out / "final.vtu", model, res.state, res.load, result=res)
    filaments = post.filament_table(model, res.state, res.load)
    write_csv(out / "filaments.csv", filaments)
    for name, table in outcome.tables.items():  # a case's own tables (the monolayer's cells and junctions)
        write_csv(out / f"{name}.csv", table)
    quantities = run_quantities(model, case, cfg, outcome, filaments)
    write_csv(out / "curve.csv", _curve_frame(outcome.curve))
    (out / "curve.partial.csv").unlink(missing_ok=True)
    return quantities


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


def _input_run_quantity(status_or_summary: Path, quantity: str) -> float | None:
    """A summary quantity of an input run from its folder (status.json or summary.json given);
    None when that run failed."""
    run_dir = status_or_summary.parent
    status = run_dir / "status.json"
    if status.exists() and json.loads(status.read_text())["status"] != "converged":
        return None
    summary = json.loads((run_dir / "summary.json").read_text())
    return summary["quantities"][quantity]["value"]


def _curve_frame(rows) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    return df.rename(columns={"time": "pseudo_time", "deformation": "deformation_1"})
