"""Total-Lagrangian Newton-Raphson with adaptive load stepping, line search and contact.

A load history is a list of `LoadStep`s.  Within a step a load fraction lam runs from 0 to 1 in
increments; every quantity of the step is ramped linearly in lam from its value at the end of
the previous step to the step's own value:

- `Dirichlet(dofs, values)`: prescribed total displacements (um) at the end of the step.  A DOF
  prescribed now but free before ramps from its current displacement.  With
  `from_step_start=True` the values are displacements over the step, added to where the step
  starts (0 holds a DOF where an earlier step left it).  For rotational DOFs the
  values are spatial rotation increments over the step (0 = clamped).  DOFs not listed are free.
- `NodalForce(dofs, values)`: external nodal forces (pN); the external force vector at the end
  of a step is exactly the sum of the step's `NodalForce`s (unlisted forces ramp to zero).
- `prestrain_scale`: multiplies every prestrain eps0 (trusses); starts from 0 before the first
  step, so a first step with the default 1.0 ramps the prestress in.
- `RigidPlane`s: rigid plates normal to a coordinate axis, moving linearly over the step,
  in contact with a set of candidate nodes through an active set (see `RigidPlane`).

Residual R(u) = f_int(u) - f_ext.  Convergence of an iteration: |R_free| <= rtol F_ref + atol
with F_ref = max(|R_constrained| + |f_ext|, |f_int|_abs) (reactions, loads, or the internal
force scale of a self-equilibrated prestress), and either |du| <= utol max(|u|, length_scale)
or the work of the correction |du . R| <= etol times the increment's largest (a buckled
microtubule's nearly neutral modes move a lot under vanishing forces).
Dirichlet conditions are imposed on the full matrix by zeroing rows/columns (the pattern never
changes).  On divergence, an inadmissible state (inverted element, NaN) or a failed linear
solve the increment is cut back (halved); after easy increments it grows.  A history that
cannot be completed raises `SolverError` naming the step, the load fraction and the last
residual, with the last converged state attached; nothing is returned that looks complete.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from endopipe.fem.assembly import SparsePattern, assemble_vector
from endopipe.fem.linsolve import LinearSolverError, make_linear_solver
from endopipe.fem.state import DofMap, State


@dataclass
class Dirichlet:
    dofs: np.ndarray
    values: np.ndarray | float = 0.0
    from_step_start: bool = False  # values are displacements over the step, not totals


@dataclass
class NodalForce:
    dofs: np.ndarray
    values: np.ndarray | float


PLANE_MODES = ("frictionless", "held", "bonded")


@dataclass
class RigidPlane:
    """Rigid plate {x : x[axis] = position} acting on `nodes` from one side.

    `side` = +1: the body lies at x[axis] >= position (plate below); -1: x[axis] <= position.
    The plate moves linearly from `start_um` to `end_um` over the step.  Contact is an active
    set: a candidate node that penetrates becomes active, and then its `axis` displacement is
    prescribed to follow the plate.  "frictionless": tangential motion free; the node is
    released when the plate would have to pull it.  "held": tangential motion free, never
    released: the node's `axis` displacement stays prescribed once it has reached the plate, so
    the plate may pull on it (the paper's suspended compression, Section 2.2.1: "vertical
    displacements were prescribed on both top and bottom sides to flatten the area being in
    contact with the microplates").  "bonded": once in contact, the node is tied to the plate in
    all three directions and never released (pipette faces).  The active set persists across
    steps for planes of the same `name`.
    """

    name: str
    nodes: np.ndarray
    axis: int
    side: int
    start_um: float
    end_um: float
    mode: str = "frictionless"

    def __post_init__(self):
        if self.axis not in (0, 1, 2):
            raise ValueError(f"RigidPlane {self.name!r}: axis must be 0, 1 or 2, not {self.axis!r}")
        if self.side not in (1, -1):
            raise ValueError(f"RigidPlane {self.name!r}: side must be +1 or -1, not {self.side!r}")
        if self.mode not in PLANE_MODES:
            raise ValueError(f"RigidPlane {self.name!r}: mode must be one of {', '.join(PLANE_MODES)}")
        self.nodes = np.asarray(self.nodes, dtype=np.int64)

    def position(self, lam: float) -> float:
        return self.start_um + lam * (self.end_um - self.start_um)


@dataclass
class LoadStep:
    name: str
    dirichlet: list = field(default_factory=list)
    forces: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    prestrain_scale: float = 1.0
    n_increments: int = 10
    max_increment: float | None = None  # fraction of the step; default 2 / n_increments
    min_increment: float = 1e-4


@dataclass
class SolverOptions:
    rtol: float = 1e-6
    atol_pN: float = 1e-6  # force floor: round-off of a stress-free state is ~1e-9 pN
    utol: float = 1e-6
    etol: float = 1e-6  # energy criterion |du . R| <= etol x the increment's largest, for floppy modes
    max_iterations: int = 25
    max_line_search: int = 5
    line_search_slope: float = 0.8  # accept if |du . R(trial)| <= this x |du . R(current)|
    easy_iterations: int = 4  # converged in at most this many -> grow the increment
    growth: float = 1.5
    max_active_set_passes: int = 30
    contact_tol_um: float = 1e-9
    contact_reactivation_um: float = 1e-4
    contact_releases_per_increment: int = 0  # releases of a node activated in the same increment (0: none)
    contact_pass_rtol: float = 1e-6  # residual rtol of active-set passes before the set settles (<= rtol: off)
    linear_solver: str = "pardiso"
    length_scale_um: float = 1.0
    keep_states: bool = False
    stabilization: tuple | None = None  # (translational DOFs, c pN/um), see _Evaluator
    log: object = None  # callable(str) for the solver log


class SolverError(RuntimeError):
    """A load history that could not be completed; carries the last converged state."""

    def __init__(self, message: str, step: str, load_fraction: float, residual: float, result: "SolveResult"):
        super().__init__(message)
        self.step = step
        self.load_fraction = load_fraction
        self.residual = residual
        self.result = result


@dataclass
class SolveResult:
    state: State
    increments: list
    dofmap: DofMap
    element_sets: list
    load: dict
    f_ext: np.ndarray
    residual: np.ndarray  # f_int - f_ext at the last converged state (reactions on constrained DOFs)
    contact_active: dict
    states: list = field(default_factory=list)
    wall_time_s: float = 0.0
    complete: bool = False
    timing: dict = field(default_factory=dict)
    # DOFs prescribed (supports and plate contacts) in the last converged increment; None before any
    constrained_dofs: np.ndarray | None = None
    contact_planes: dict = field(default_factory=dict)  # plane name -> RigidPlane (its axis and mode)

    def reaction(self, dofs) -> np.ndarray:
        """Support reactions (f_int - f_ext) at `dofs` in the final state (pN)."""
        return self.residual[np.asarray(dofs, dtype=np.int64)]


class _Evaluator:
    """Sums the element sets' contributions on a fixed sparsity pattern.

    Optional stabilisation (`stabilization = (translational dofs, c_pN_per_um)`, c one value
    or one per DOF): a spring of stiffness c from every listed DOF to its value at the start of
    the increment, i.e. a pseudo-viscous force c (u - u_start) that vanishes as the increment
    shrinks.  It pins nearly neutral modes (a buckled microtubule star: centrosome and MT inner
    nodes, held by nothing else; a sphere's tilt between plates touching its poles) so that
    Newton can converge; its largest force is logged per increment.
    """

    def __init__(self, element_sets, dofmap: DofMap, stabilization=None):
        self.element_sets = list(element_sets)
        self.n = dofmap.n_dofs
        self.dof_maps = [np.asarray(es.dofs, dtype=np.int64) for es in self.element_sets]
        self.pattern = SparsePattern(self.dof_maps, self.n)
        self.time_assembly_s = 0.0
        self.stab_dofs = np.zeros(0, dtype=np.int64)
        self.stab_c = np.zeros(0)
        if stabilization is not None:
            dofs = np.asarray(stabilization[0], dtype=np.int64).reshape(-1)
            c = np.broadcast_to(np.asarray(stabilization[1], dtype=float), dofs.shape)
            if np.unique(dofs).size != dofs.size:
                raise ValueError("stabilization: a DOF is listed twice")
            if dofs.size and dofs.max() >= 3 * dofmap.n_nodes:
                raise ValueError("stabilization acts on translational DOFs only")
            self.stab_dofs, self.stab_c = dofs[c > 0.0], c[c > 0.0].copy()
        self.stab_ref = None

    def start_increment(self, state: State):
        self.stab_ref = state.u_um.reshape(-1)[self.stab_dofs].copy()

    def stabilization_force(self, state: State) -> np.ndarray:
        if not self.stab_dofs.size or self.stab_ref is None:
            return np.zeros(0)
        return self.stab_c * (state.u_um.reshape(-1)[self.stab_dofs] - self.stab_ref)

    def admissible(self, state: State) -> bool:
        return all(es.admissible(state) for es in self.element_sets)

    def evaluate(self, state: State, load: dict, with_tangent: bool = True):
        t0 = time.perf_counter()
        fes, kes = [], []
        for es in self.element_sets:
            fe, ke = es.evaluate(state, load)
            fes.append(fe)
            kes.append(ke)
        f_int = assemble_vector(self.dof_maps, fes, self.n)
        f_abs = assemble_vector(self.dof_maps, [np.abs(fe) for fe in fes], self.n)
        data = self.pattern.assemble_matrix_data(kes) if with_tangent else None
        if self.stab_dofs.size:
            f_int[self.stab_dofs] += self.stabilization_force(state)
            if data is not None:
                data[self.pattern.diagonal_position[self.stab_dofs]] += self.stab_c
        self.time_assembly_s += time.perf_counter() - t0
        return f_int, f_abs, data


def _as_values(values, n: int) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return np.broadcast_to(v, (n,)).copy() if v.ndim == 0 else v.reshape(n).copy()


def _current_dof_values(state: State, dofs: np.ndarray) -> np.ndarray:
    n_t = state.u_um.size
    out = np.zeros(dofs.size)
    trans = dofs < n_t
    out[trans] = state.u_um.reshape(-1)[dofs[trans]]
    return out  # rotational DOFs: increments over the step start from 0


def solve(element_sets, dofmap: DofMap, state0: State, steps: list, options: SolverOptions | None = None,
          on_increment=None, resume: SolveResult | None = None, stabilization=None) -> SolveResult:
    """Run the load history `steps`; see the module docstring.

    `on_increment(record, state, result)` is called after every converged increment (e.g. to
    write curves as they come).  `resume`: continue from an earlier result (its state, loads,
    prestrain scale and contact active sets) instead of from `state0` at zero load.
    `stabilization`: (translational DOFs, c in pN/um), see `_Evaluator`.
    """
    opt = options or SolverOptions()
    log = opt.log or (lambda msg: None)
    wall0 = time.perf_counter()
    ev = _Evaluator(element_sets, dofmap, stabilization or opt.stabilization)
    solver = make_linear_solver(opt.linear_solver)
    n = dofmap.n_dofs
    n_t = 3 * dofmap.n_nodes
    state = state0.copy()
    f_ext_prev = np.zeros(n)
    prestrain_prev = 0.0
    active: dict[str, dict] = {}  # plane name -> {node: tied displacement (3,) or None}
    time_offset = 0
    if resume is not None:
        state = resume.state.copy()
        f_ext_prev = resume.f_ext.copy()
        prestrain_prev = float(resume.load.get("prestrain_scale", 0.0))
        active = {k: {node: (None if v is None else v.copy()) for node, v in d.items()}
                  for k, d in resume.contact_active.items()}
        time_offset = int(round(resume.increments[-1]["time"])) if resume.increments else 0
    increments: list = []
    states: list = []
    residual0 = resume.residual.copy() if resume is not None else np.zeros(n)
    result = SolveResult(state, increments, dofmap, ev.element_sets, {"prestrain_scale": prestrain_prev}, f_ext_prev,
                         residual0, active, states)
    if resume is not None:
        result.constrained_dofs = resume.constrained_dofs
        result.contact_planes = dict(resume.contact_planes)
    time_linear = 0.0

    for step_index, step in enumerate(steps):
        # --- what this step ramps ----------------------------------------------------------
        d_dofs, d_end, d_relative = [], [], []
        for bc in step.dirichlet:
            dofs = np.asarray(bc.dofs, dtype=np.int64).reshape(-1)
            d_dofs.append(dofs)
            d_end.append(_as_values(bc.values, dofs.size))
            d_relative.append(np.full(dofs.size, bool(bc.from_step_start)))
        d_dofs = np.concatenate(d_dofs) if d_dofs else np.zeros(0, dtype=np.int64)
        d_end = np.concatenate(d_end) if d_end else np.zeros(0)
        d_relative = np.concatenate(d_relative) if d_relative else np.zeros(0, dtype=bool)
        if np.unique(d_dofs).size != d_dofs.size:
            raise ValueError(f"step {step.name!r}: a DOF is prescribed twice")
        if d_dofs.size and (d_dofs.min() < 0 or d_dofs.max() >= n):
            raise ValueError(f"step {step.name!r}: prescribed DOF index out of range 0..{n - 1}")
        d_start = _current_dof_values(state, d_dofs)
        if np.any(d_end[d_dofs >= n_t] != 0.0):
            raise ValueError(f"step {step.name!r}: prescribed rotations must be 0 (clamped); "
                             "apply a moment with NodalForce instead")
        # rotation values are increments over the step already
        shifted = d_relative & (d_dofs < n_t)
        d_end[shifted] += d_start[shifted]
        f_ext_end = np.zeros(n)
        for fl in step.forces:
            dofs = np.asarray(fl.dofs, dtype=np.int64).reshape(-1)
            np.add.at(f_ext_end, dofs, _as_values(fl.values, dofs.size))
        f_ext_start = f_ext_prev.copy()
        ps_start, ps_end = prestrain_prev, float(step.prestrain_scale)
        for plane in step.contacts:
            active.setdefault(plane.name, {})
            result.contact_planes[plane.name] = plane
        # nodes touching a plate where the step starts are in contact from the first solve
        _activate_penetrating(step, 0.0, state, active, opt, {}, touching=True)

        def targets(lam: float, st: State):
            """Constrained DOFs and their prescribed displacement values at load fraction lam."""
            dofs = [d_dofs]
            vals = [d_start + lam * (d_end - d_start)]
            taken = set(d_dofs.tolist())
            for plane in step.contacts:
                pos = plane.position(lam)
                for node, tied in active[plane.name].items():
                    ndofs = 3 * node + np.arange(3)
                    nvals = np.empty(3)
                    nvals[:] = tied if tied is not None else st.u_um[node]
                    nvals[plane.axis] = pos - st.x0_um[node, plane.axis]
                    sel = [k for k in range(3) if plane.mode == "bonded" or k == plane.axis]
                    sel = [k for k in sel if int(ndofs[k]) not in taken]
                    dofs.append(ndofs[sel])
                    vals.append(nvals[sel])
                    taken.update(int(ndofs[k]) for k in sel)
            return np.concatenate(dofs).astype(np.int64), np.concatenate(vals)

        def load_at(lam: float) -> dict:
            return {"prestrain_scale": ps_start + lam * (ps_end - ps_start)}

        # --- increments ---------------------------------------------------------------------
        lam = 0.0
        dlam = 1.0 / max(1, step.n_increments)
        dlam_max = step.max_increment or min(1.0, 2.0 / max(1, step.n_increments))
        cutbacks_total = 0
        last_residual = np.nan
        def cost_mark() -> dict:
            """Cost counters now, for a record's costs since the last converged increment."""
            return {"assembly_s": ev.time_assembly_s, "linear_solve_s": time_linear,
                    "factorisations": getattr(solver, "factorisations", 0) or 0, "cutbacks": 0}

        mark = cost_mark()
        while lam < 1.0 - 1e-12:
            dlam = min(dlam, 1.0 - lam)
            lam_new = lam + dlam
            t_inc = time.perf_counter()
            ev.start_increment(state)
            outcome = _solve_increment(ev, solver, state, step, lam, lam_new, targets, load_at,
                                       f_ext_start, f_ext_end, active=active,
                                       opt=opt, log=log)
            time_linear += outcome.get("time_linear", 0.0)
            last_residual = outcome.get("residual", np.nan)
            if not outcome["ok"]:
                cutbacks_total += 1
                mark["cutbacks"] += 1
                log(f"step {step.name!r} increment lam {lam:.5f} -> {lam_new:.5f} failed: {outcome['reason']}; cutting back")
                for name, saved in outcome.get("active_backup", {}).items():
                    active[name] = saved
                dlam *= 0.5
                if dlam < step.min_increment:
                    result.state = state
                    result.wall_time_s = time.perf_counter() - wall0
                    msg = (f"step {step_index + 1} ({step.name!r}) did not converge at load fraction {lam_new:.4f} "
                           f"(last converged {lam:.4f}) after {cutbacks_total} cut-backs; increment fell below "
                           f"{step.min_increment:g}; last failure: {outcome['reason']}; last residual "
                           f"{last_residual:.3e} pN.")
                    log(msg)
                    raise SolverError(msg, step.name, lam, last_residual, result)
                continue
            state = outcome["state"]
            lam = lam_new
            rec = {
                "step": step.name, "step_index": time_offset + step_index, "load_fraction": lam,
                "time": time_offset + step_index + lam,
                "iterations": outcome["iterations"], "residual_history_pN": outcome["history"],
                "active_set_passes": outcome["passes"], "cutbacks": cutbacks_total,
                "active_contacts": {k: len(v) for k, v in active.items()},
                "wall_time_s": time.perf_counter() - t_inc,
                "stabilization_force_max_pN": float(np.abs(ev.stabilization_force(state)).max(initial=0.0)),
                # since the previous converged increment, its cut-back attempts included
                "cutbacks_before": mark["cutbacks"],
                "assembly_s": ev.time_assembly_s - mark["assembly_s"],
                "linear_solve_s": time_linear - mark["linear_solve_s"],
                "factorisations": cost_mark()["factorisations"] - mark["factorisations"],
            }
            mark = cost_mark()
            result.residual = outcome["residual_vector"]
            result.constrained_dofs = outcome["constrained_dofs"]
            result.f_ext = outcome["f_ext"]
            result.load = load_at(lam)
            result.state = state
            increments.append(rec)
            if opt.keep_states:
                states.append(state.copy())
            log(f"step {step.name!r} lam {lam:.5f}: {rec['iterations']} iterations, residuals "
                + " ".join(f"{r:.2e}" for r in rec["residual_history_pN"]))
            if on_increment is not None:
                on_increment(rec, state, result)
            # easy: few Newton iterations per contact pass (each pass restarts Newton)
            if outcome["iterations"] <= opt.easy_iterations * outcome["passes"]:
                dlam = min(dlam * opt.growth, dlam_max)
        f_ext_prev = f_ext_end
        prestrain_prev = ps_end
    result.wall_time_s = time.perf_counter() - wall0
    result.complete = True
    if hasattr(solver, "krylov_solves"):
        log(f"linear solver {solver.name}: {solver.solves} solves, {solver.factorisations} factorisations, "
            f"{solver.krylov_solves} by GMRES on an earlier factorisation ({solver.krylov_iterations} GMRES iterations)")
    result.timing = {"assembly_s": ev.time_assembly_s, "linear_solve_s": time_linear, "total_s": result.wall_time_s,
                     "linear_solves": getattr(solver, "solves", None), "factorisations": getattr(solver, "factorisations", None)}
    return result


def _solve_increment(ev, solver, state0, step, lam0, lam1, targets, load_at, f_ext_start, f_ext_end,
                     active, opt, log):
    """Newton iterations (inside an active-set loop) for one increment lam0 -> lam1."""
    backup = {k: dict(v) for k, v in active.items()}
    load = load_at(lam1)
    f_ext = f_ext_start + lam1 * (f_ext_end - f_ext_start)
    n = ev.n
    n_t = state0.x0_um.size  # DOFs from here on are rotations
    state = state0
    t_lin = 0.0
    total_iters = 0
    history = []
    contact_history: dict = {}
    # With contact, the passes that still revise the active set are converged loosely
    # (rtol = contact_pass_rtol); once a pass leaves the set unchanged, Newton goes on to the
    # full tolerance with that set.
    loose = bool(step.contacts) and opt.contact_pass_rtol > opt.rtol
    for pass_no in range(opt.max_active_set_passes):
        c_dofs, c_vals = targets(lam1, state)
        constrained = np.zeros(n, dtype=bool)
        constrained[c_dofs] = True
        # prescribed increments relative to the current state
        current = _current_dof_values(state, c_dofs)
        du_c = c_vals - current
        du_c[c_dofs >= n_t] = 0.0  # prescribed rotations are clamps (checked in solve)
        converged = False
        last_du_ok = False
        first_work, last_work = 0.0, np.inf  # |du . R| of the first and the last correction
        cached = None  # evaluation of the state accepted by the line search
        for it in range(opt.max_iterations):
            f_int, f_abs, data = cached if cached is not None else ev.evaluate(state, load)
            cached = None
            r = f_int - f_ext
            if not np.all(np.isfinite(r)) or not np.all(np.isfinite(data)):
                return {"ok": False, "reason": "non-finite residual or tangent", "active_backup": backup,
                        "time_linear": t_lin}
            r_free = np.where(constrained, 0.0, r)
            f_ref = max(np.linalg.norm(np.where(constrained, r, 0.0)) + np.linalg.norm(f_ext), np.linalg.norm(f_abs))
            tol = (opt.contact_pass_rtol if loose else opt.rtol) * f_ref + opt.atol_pN
            res = float(np.linalg.norm(r_free))
            history.append(res)
            # a prescribed move still to impose (a node activated inside Newton) is never converged
            pending = bool(np.any(du_c != 0.0))
            if not pending and res <= tol and (it == 0 or last_du_ok or last_work <= opt.etol * first_work):
                converged = True
                break
            if not pending and it > 0 and (res <= 1e-3 * tol or (loose and res <= tol)):
                converged = True
                break
            # K du = -r on free DOFs, du = du_c on constrained ones
            diag = np.abs(data[ev.pattern.diagonal_position]).mean() or 1.0
            rhs = -r_free
            if np.any(du_c != 0.0):
                prescribed = np.zeros(n)
                prescribed[c_dofs] = du_c
                rhs -= np.where(constrained, 0.0, ev.pattern.matrix(data) @ prescribed)
            rhs[c_dofs] = diag * du_c
            mod = ev.pattern.dirichlet_data(data, constrained, diag)
            t0 = time.perf_counter()
            try:
                du = solver.solve(ev.pattern, mod, rhs)
            except LinearSolverError as exc:
                return {"ok": False, "reason": str(exc), "active_backup": backup, "time_linear": t_lin, "residual": res}
            t_lin += time.perf_counter() - t0
            du[c_dofs] = du_c
            du_c = np.zeros_like(du_c)
            # line search, also backing off inadmissible states.  A step is accepted when it
            # lowers the residual norm or the slope du . R (Crisfield's energy criterion: the
            # residual norm of slender beams rises in the first iterate although Newton converges)
            alpha, trial = 1.0, None
            du_free = np.where(constrained, 0.0, du)
            slope0 = abs(float(du_free @ r_free))
            last_work = slope0
            first_work = max(first_work, slope0)
            for _ls in range(opt.max_line_search + 1):
                cand = state.updated(alpha * du)
                if ev.admissible(cand):
                    if _ls == opt.max_line_search or it == 0:
                        trial = cand
                        break
                    evaluated = ev.evaluate(cand, load)
                    r_vec = np.where(constrained, 0.0, evaluated[0] - f_ext)
                    r_try = np.linalg.norm(r_vec)
                    if np.isfinite(r_try) and (r_try <= max(res, tol)
                                               or abs(float(du_free @ r_vec)) <= opt.line_search_slope * slope0):
                        trial, cached = cand, evaluated
                        break
                alpha *= 0.5
            if trial is None:
                return {"ok": False, "reason": "inadmissible state (inverted element or NaN) even after line search",
                        "active_backup": backup, "time_linear": t_lin, "residual": res}
            if alpha < 1.0 and any(du[c_dofs] != 0):
                # a partial step must not leave prescribed DOFs off their targets
                trial = trial.updated(np.where(constrained, (1.0 - alpha) * du, 0.0))
                cached = None
                if not ev.admissible(trial):
                    return {"ok": False, "reason": "inadmissible state while imposing prescribed displacements",
                            "active_backup": backup, "time_linear": t_lin, "residual": res}
            state = trial
            total_iters += 1
            u_norm = np.linalg.norm(state.u_um)
            last_du_ok = np.linalg.norm(alpha * du) <= opt.utol * max(u_norm, opt.length_scale_um)
            # nodes that penetrate a plate join the active set at once (inside Newton), so a
            # pass does not have to converge with them off the plate first
            if step.contacts and _activate_penetrating(step, lam1, state, active, opt, contact_history):
                c_dofs, c_vals = targets(lam1, state)
                constrained = np.zeros(n, dtype=bool)
                constrained[c_dofs] = True
                du_c = c_vals - _current_dof_values(state, c_dofs)
                du_c[c_dofs >= n_t] = 0.0
                last_du_ok = False
        if not converged:
            worst = int(np.argmax(np.abs(du)))
            where = (f"node {worst // 3} ({'xyz'[worst % 3]})" if worst < 3 * state.x0_um.shape[0]
                     else f"rotation DOF {worst}")
            return {"ok": False, "reason": f"no convergence in {opt.max_iterations} iterations "
                    f"(residual {history[-1]:.3e} pN, tolerance {tol:.3e} pN; last correction "
                    f"{np.linalg.norm(du):.2e} um, largest at {where}; worst residual at "
                    f"node {int(np.argmax(np.abs(r_free))) // 3})", "active_backup": backup,
                    "time_linear": t_lin, "residual": history[-1]}
        changed = _update_active_sets(step, lam1, state, r, active, opt, contact_history)
        if not changed and loose:
            loose = False  # the set has settled: converge fully with it
            continue
        if not changed:
            return {"ok": True, "state": state, "iterations": total_iters, "history": history, "passes": pass_no + 1,
                    "residual_vector": r, "f_ext": f_ext, "time_linear": t_lin, "residual": history[-1],
                    "constrained_dofs": c_dofs}
    return {"ok": False, "reason": f"contact active set did not settle in {opt.max_active_set_passes} passes",
            "active_backup": backup, "time_linear": t_lin, "residual": history[-1] if history else np.nan}


def _activate_penetrating(step, lam, state, active, opt, history, touching: bool = False) -> bool:
    """Put nodes that penetrate a plate (with `touching`, also those within `contact_tol_um`
    of it) into its active set; True if any was added.

    A node released earlier in this increment is re-activated only if it penetrates by more
    than `contact_reactivation_um` (anti-cycling, see `_update_active_sets`).
    """
    changed = False
    x = state.x_um
    for plane in step.contacts:
        act = active[plane.name]
        gap = plane.side * (x[plane.nodes, plane.axis] - plane.position(lam))
        hit = gap <= opt.contact_tol_um if touching else gap < -opt.contact_tol_um
        for node, g in zip(plane.nodes[hit], gap[hit]):
            node = int(node)
            if node in act:
                continue
            if history.get((plane.name, node)) == "released" and g > -opt.contact_reactivation_um:
                continue
            act[node] = state.u_um[node].copy() if plane.mode == "bonded" else None
            history[(plane.name, node)] = "activated"
            changed = True
    return changed


def _update_active_sets(step, lam, state, r, active, opt, history) -> bool:
    """After a converged pass: activate penetrating nodes, release frictionless nodes the plate
    would pull.  True if the active set changed.

    Anti-cycling within one increment (`history`: (plane, node) -> "activated"/"released",
    and ("releases", plane, node) -> count): a node activated in this increment is released
    at most `contact_releases_per_increment` times in it (default 0: never; an intermediate
    Newton iterate can push a node through the plate that the converged state would pull on,
    which leaves a small adhesive force), and a node released in it is re-activated only if
    it penetrates by more than `contact_reactivation_um`.  The next increment starts from a
    clean slate.
    """
    changed = _activate_penetrating(step, lam, state, active, opt, history)
    for plane in step.contacts:
        if plane.mode != "frictionless":
            continue
        act = active[plane.name]
        # reaction r = f_int - f_ext is the force the plate exerts on the body; compression
        # means it points into the body (along +side)
        scale = opt.atol_pN + 1e-9 * np.abs(r).max()
        for node in list(act):
            releases = history.get(("releases", plane.name, node), 0)
            if history.get((plane.name, node)) == "activated" and releases >= opt.contact_releases_per_increment:
                continue
            if plane.side * r[3 * node + plane.axis] < -scale:
                del act[node]
                history[(plane.name, node)] = "released"
                history[("releases", plane.name, node)] = releases + 1
                changed = True
    return changed


def _active_nodes(result: SolveResult, plane: RigidPlane) -> np.ndarray:
    """The plate's active nodes at the end of `result`, sorted."""
    return np.array(sorted(result.contact_active.get(plane.name, {})), dtype=np.int64)


def plane_pulling_force_pN(result: SolveResult, plane: RigidPlane) -> float:
    """Sum of the `axis` reactions with which the plate pulls on its active nodes (pN, >= 0):
    a plate with `side` s pulls where s r < 0 (zero for a frictionless plate at equilibrium,
    but for nodes kept in the increment that activated them)."""
    nodes = _active_nodes(result, plane)
    if nodes.size == 0:
        return 0.0
    r = plane.side * result.residual[3 * nodes + plane.axis]
    return float(np.clip(-r, 0.0, None).sum())


def plane_force(result: SolveResult, plane: RigidPlane) -> np.ndarray:
    """Total force (3,) the plate exerts on the body (pN), from the reactions of its active nodes."""
    nodes = _active_nodes(result, plane)
    if nodes.size == 0:
        return np.zeros(3)
    return result.residual[(3 * nodes[:, None] + np.arange(3)).ravel()].reshape(-1, 3).sum(axis=0)
