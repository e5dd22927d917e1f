"""Total-Lagrangian Newton-Raphson with adaptive load stepping, line search and active sets.

`solve` runs a load history (`endopipe.fem.steps`: what a step ramps, and how) on a list of
element sets (`endopipe.fem.elements`: the protocol they follow); it asks a step's constraint
sets (`endopipe.fem.contact`: rigid plates) only through their protocol.  A numerical
stabilisation (`SolverOptions.stabilization`) joins the element sets as one more
(`endopipe.fem.elements.stabilization`).

Residual R(u) = f_int(u) - f_ext - f_c(u), f_c the forces of constraint sets that exert them
(penalty plates; their stiffness joins the tangent).  Convergence of an iteration: |R_free| <=
rtol F_ref + atol with F_ref = max(|R_constrained| + |f_c| + |f_ext|, |f_int|_abs) (reactions,
loads, or the internal force scale of a self-equilibrated prestress), and either |du| <= utol max(|u|, length_scale)
or the work of the correction |du . R| <= etol times the increment's largest (a buckled
microtubule's nearly neutral modes move a lot under vanishing forces).
Dirichlet conditions are imposed on the full matrix by zeroing rows/columns (the pattern never
changes).  Periodic constraints (`endopipe.fem.periodic`) are eliminated: the slaves' entries
are assembled into their masters' and their rows kept as identity rows.  On divergence, an inadmissible state (inverted element, NaN) or a failed linear
solve the increment is cut back (halved); after easy increments it grows.  A history that
cannot be completed raises `SolverError` naming the step, the load fraction and the last
residual, with the last converged state attached; nothing is returned that looks complete.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from endopipe.fem.assembly import SparsePattern, assemble_vector
from endopipe.fem.contact import PenaltyPlanes, PlaneContacts, ProvisionalSupport
from endopipe.fem.elements import declared_load_parameters
from endopipe.fem.elements.stabilization import PseudoViscousStabilization
from endopipe.fem.linsolve import LinearSolverError, make_linear_solver
from endopipe.fem.periodic import PeriodicConstraints
from endopipe.fem.state import DofMap, State
from endopipe.fem.steps import LoadStep, SolveResult, SolverOptions


class SolverError(RuntimeError):
    """A load history that could not be completed; carries the last converged state."""

    def __init__(self, message: str, step: str, load_fraction: float, residual: float, result: SolveResult):
        super().__init__(message)
        self.step = step
        self.load_fraction = load_fraction
        self.residual = residual
        self.result = result

    def __reduce__(self):
        """Picklable (e.g. raised in a worker process): the same message, step, load fraction,
        residual and result."""
        return (type(self), (str(self), self.step, self.load_fraction, self.residual, self.result))


@dataclass
class IncrementOutcome:
    """What one increment came to: converged (`ok`, with the fields below `residual_pN`), or
    failed for `reason` (it is then cut back)."""

    ok: bool
    reason: str = ""
    time_linear_s: float = 0.0  # spent in linear solves
    residual_pN: float = np.nan  # |R_free| of the last iterate (NaN if none was finite)
    state: State | None = None
    iterations: int = 0  # Newton iterations over all active-set passes
    residual_history_pN: list = field(default_factory=list)
    passes: int = 0  # active-set passes
    updates_in_newton: int = 0  # contact-set changes made inside Newton (SolverOptions.contact_update "in_newton")
    bonded_joins: int = 0  # nodes tied to a bonded plate in this increment
    residual_vector: np.ndarray | None = None  # f_int - f_ext at `state`
    f_ext: np.ndarray | None = None
    constrained_dofs: np.ndarray | None = None
    predicted: bool = False  # the first iterate was the secant predictor (SolverOptions.predictor)
    contact_penetration_max_um: float = 0.0  # deepest penetration of a penalty plate (SolverOptions.contact)


def _next_increment(dlam: float, outcome: IncrementOutcome, opt: SolverOptions, dlam_max: float,
                    dlam_min: float) -> float:
    """The size of the increment after a converged one of size `dlam`, from its Newton
    iterations per contact set (each active-set pass restarts Newton; with contact_update
    "in_newton" a set changed inside Newton counts as a pass would): grown by opt.growth if
    at most opt.easy_iterations, up to `dlam_max`; shrunk by 1 / opt.growth if at least
    opt.hard_iterations (when set), down to `dlam_min`; else kept.  With opt.grow_after_bonding
    False, an increment in which nodes were tied to a bonded plate is never easy: where a node
    is tied depends on the increments (a bonded contact is history-dependent), so a spreading
    bonded zone keeps its increments."""
    per_set = outcome.iterations / max(1, outcome.passes + outcome.updates_in_newton)
    if per_set <= opt.easy_iterations and (opt.grow_after_bonding or not outcome.bonded_joins):
        return min(dlam * opt.growth, dlam_max)
    if opt.hard_iterations and per_set >= opt.hard_iterations:
        return max(dlam / opt.growth, dlam_min)
    return dlam


class _IncrementFailed(Exception):
    """Raised inside an increment that cannot converge; becomes a failed `IncrementOutcome`."""

    def __init__(self, reason: str, residual_pN: float = np.nan):
        super().__init__(reason)
        self.reason = reason
        self.residual_pN = residual_pN


class _Evaluator:
    """Sums the element sets' contributions on a fixed sparsity pattern; with `periodic`
    constraints, each slave translation's entries into its master's (the reduced system
    T^T K T, T^T R; `endopipe.fem.periodic`), the slave rows left empty."""

    def __init__(self, element_sets, dofmap: DofMap, periodic: PeriodicConstraints | None = None):
        self.element_sets = list(element_sets)
        self.n = dofmap.n_dofs
        self.periodic = periodic
        self.dof_maps = [np.asarray(es.dofs, dtype=np.int64) for es in self.element_sets]
        if periodic is not None:
            alias = periodic.alias(self.n)
            self.dof_maps = [alias[dofs] for dofs in self.dof_maps]
        self.slave_mask = np.zeros(self.n, dtype=bool) if periodic is None else periodic.slave_mask(self.n)
        self.pattern = SparsePattern(self.dof_maps, self.n)
        self.force_reference_sets = [k for k, es in enumerate(self.element_sets)
                                     if getattr(es, "in_force_reference", True)]
        self.time_assembly_s = 0.0

    def start_increment(self, state: State):
        for es in self.element_sets:
            if hasattr(es, "start_increment"):
                es.start_increment(state)

    def admissible(self, state: State) -> bool:
        return all(es.admissible(state) for es in self.element_sets)

    def evaluate(self, state: State, load: dict, with_tangent: bool = True):
        """(f_int, |f_int|_abs over the sets in the force reference, tangent data or None)."""
        t0 = time.perf_counter()
        fes, kes = [], []
        for es in self.element_sets:
            fe, ke = es.evaluate(state, load)
            fes.append(fe)
            kes.append(ke)
        f_int = assemble_vector(self.dof_maps, fes, self.n)
        ref = self.force_reference_sets
        f_abs = assemble_vector([self.dof_maps[k] for k in ref], [np.abs(fes[k]) for k in ref], self.n)
        data = self.pattern.assemble_matrix_data(kes) if with_tangent else None
        self.time_assembly_s += time.perf_counter() - t0
        return f_int, f_abs, data


# --- what a step ramps ------------------------------------------------------------------------
@dataclass
class _StepLoads:
    """A step's prescribed displacements, external forces and load parameters, each ramped
    linearly in lam from its value where the step starts to the step's own."""

    dirichlet_dofs: np.ndarray
    dirichlet_start_um: np.ndarray
    dirichlet_end_um: np.ndarray
    f_ext_start: np.ndarray
    f_ext_end: np.ndarray
    parameters_start: dict
    parameters_end: dict
    # F - I of the periodic constraints where the step starts and ends (LoadStep.deformation_gradient)
    displacement_gradient_start: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    displacement_gradient_end: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def displacement_gradient_at(self, lam: float) -> np.ndarray:
        start, end = self.displacement_gradient_start, self.displacement_gradient_end
        return start + lam * (end - start)

    def dirichlet_at(self, lam: float) -> np.ndarray:
        return self.dirichlet_start_um + lam * (self.dirichlet_end_um - self.dirichlet_start_um)

    def f_ext_at(self, lam: float) -> np.ndarray:
        return self.f_ext_start + lam * (self.f_ext_end - self.f_ext_start)

    def load_at(self, lam: float) -> dict:
        """The load parameters at lam, as the element sets get them."""
        end = self.parameters_end
        return {name: start + lam * (end[name] - start) for name, start in self.parameters_start.items()}


def _as_values(values, n: int) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return np.broadcast_to(v, (n,)).copy() if v.ndim == 0 else v.reshape(n).copy()


def _current_dof_values(state: State, dofs: np.ndarray) -> np.ndarray:
    n_t = state.u_um.size
    out = np.zeros(dofs.size)
    trans = dofs < n_t
    out[trans] = state.u_um.reshape(-1)[dofs[trans]]
    return out  # rotational DOFs: increments over the step start from 0


def _dirichlet_end_values(step: LoadStep, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The step's prescribed DOFs, their values and whether each is relative to the step start."""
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
    return d_dofs, d_end, d_relative


def _step_loads(step: LoadStep, state: State, dofmap: DofMap, f_ext_prev: np.ndarray, parameters_prev: dict,
                declared: dict, periodic: PeriodicConstraints | None = None,
                gradient_prev: np.ndarray | None = None) -> _StepLoads:
    """What `step` ramps, starting from `state`, the previous step's forces, parameters and
    macroscopic displacement gradient F - I."""
    n, n_t = dofmap.n_dofs, 3 * dofmap.n_nodes
    d_dofs, d_end, d_relative = _dirichlet_end_values(step, n)
    gradient_end = np.zeros((3, 3))
    if step.deformation_gradient is not None:
        if periodic is None:
            raise ValueError(f"step {step.name!r}: a deformation_gradient is the periodic constraints' load; "
                             "this history has none")
        gradient_end = np.asarray(step.deformation_gradient, float).reshape(3, 3) - np.eye(3)
    if periodic is not None:
        periodic.check_not_prescribed(d_dofs, f"step {step.name!r}: a Dirichlet condition")
    d_start = _current_dof_values(state, d_dofs)
    if np.any(d_end[d_dofs >= n_t] != 0.0):
        raise ValueError(f"step {step.name!r}: prescribed rotations must be 0 (clamped); "
                         "apply a moment with NodalForce instead")
    # rotation values are increments over the step already
    shifted = d_relative & (d_dofs < n_t)
    d_end[shifted] += d_start[shifted]
    f_ext_end = np.zeros(n)
    alias = None if periodic is None else periodic.alias(n)  # a slave's load acts on its master (T^T f)
    for fl in step.forces:
        dofs = np.asarray(fl.dofs, dtype=np.int64).reshape(-1)
        np.add.at(f_ext_end, dofs if alias is None else alias[dofs], _as_values(fl.values, dofs.size))
    parameters_end = {name: float(step.parameters.get(name, p.step_default)) for name, p in declared.items()}
    gradient_start = np.zeros((3, 3)) if gradient_prev is None else np.asarray(gradient_prev, float).copy()
    return _StepLoads(d_dofs, d_start, d_end, f_ext_prev.copy(), f_ext_end, dict(parameters_prev), parameters_end,
                      gradient_start, gradient_end)


def _check_parameters(steps: list, declared: dict) -> None:
    """Every parameter a step names must be one that an element set takes."""
    for step in steps:
        unknown = [name for name in step.parameters if name not in declared]
        if unknown:
            raise ValueError(f"step {step.name!r}: no element set takes the load parameter "
                             f"{', '.join(map(repr, unknown))}; the element sets take: "
                             f"{', '.join(map(repr, declared)) or 'none'}")


def _step_constraints(step: LoadStep, result: SolveResult, opt: SolverOptions) -> list:
    """The constraint sets of `step` (its contact plates, then its provisional supports, which
    read the plates' active sets), the active sets kept in `result`."""
    if not step.contacts:
        if step.provisional_supports:
            raise ValueError(f"step {step.name!r}: provisional supports need the plates that release them")
        return []
    penalised = [p for p in step.contacts if opt.contact != "active_set" and p.mode == "frictionless"]
    exact = [p for p in step.contacts if p not in penalised]
    sets = [PlaneContacts(exact, result.contact_active, result.contact_planes, opt)] if exact else []
    if penalised:
        sets.append(PenaltyPlanes(penalised, result.contact_active, result.contact_planes, opt))
    for dofs, plane_names in step.provisional_supports:
        unknown = [n for n in plane_names if n not in {p.name for p in exact if p.mode == "bonded"}]
        if unknown:
            raise ValueError(f"step {step.name!r}: a provisional support is released by bonded plates of "
                             f"the step; {', '.join(map(repr, unknown))} is none")
        sets.append(ProvisionalSupport(dofs, plane_names, result.contact_active))
    return sets


def _targets(loads: _StepLoads, constraints: list, lam: float, state: State) -> tuple[np.ndarray, np.ndarray]:
    """Constrained DOFs and their prescribed displacement values at load fraction lam."""
    dofs = [loads.dirichlet_dofs]
    values = [loads.dirichlet_at(lam)]
    taken = set(loads.dirichlet_dofs.tolist())
    for constraint in constraints:
        c_dofs, c_values = constraint.prescribed(lam, state, taken)
        dofs.append(c_dofs)
        values.append(c_values)
    return np.concatenate(dofs).astype(np.int64), np.concatenate(values)


# --- the load history ---------------------------------------------------------------------------
def solve(element_sets, dofmap: DofMap, state0: State, steps: list, options: SolverOptions | None = None,
          on_increment=None, resume: SolveResult | None = None, stabilization=None, on_checkpoint=None,
          restart: "Checkpoint | None" = None, periodic: PeriodicConstraints | None = None) -> SolveResult:
    """Run the load history `steps`; see the module docstring and `endopipe.fem.steps`.

    `on_increment(record, state, result)` is called after every converged increment (e.g. to
    write curves as they come).  `resume`: continue from an earlier result (its state, loads,
    load parameters and contact active sets) instead of from `state0` at zero load.
    `stabilization`: (translational DOFs, c in pN/um), see
    `endopipe.fem.elements.stabilization`.

    `on_checkpoint(checkpoint)`: called after every converged increment (after `on_increment`)
    with a `Checkpoint`, everything the history needs to go on from there; `restart`: such a
    checkpoint of this same call (same element sets, steps and options), to go on from it.  The
    history then makes the same increments as it would have without the stop, so the result is
    the same bit for bit (with a linear solver that keeps no factorisation between solves).  A
    step with plates or provisional supports keeps active sets a checkpoint does not hold: its
    checkpoints say `resumable` False, and a restart from one is refused.

    `periodic`: `endopipe.fem.periodic.PeriodicConstraints`, u_slave = u_master + (F - I) a,
    with F each step's `LoadStep.deformation_gradient` (ramped like every load; the identity
    where a step names none).  `state0` must satisfy them at F = I (e.g. u = 0).  A slave
    node prescribed by a Dirichlet condition or a plate is an error.
    """
    opt = options or SolverOptions()
    return _History(element_sets, dofmap, opt, stabilization or opt.stabilization, on_increment,
                    on_checkpoint, periodic).run(state0, steps, resume, restart)


@dataclass
class Checkpoint:
    """Where a history stands after a converged increment (see `solve`): the step, its load
    fraction, the next increment's size, the cut-backs so far, the state where the step's last
    increment started (the secant predictor's), the step's starting state and loads, and the
    result so far."""

    step_index: int
    lam: float
    dlam: float
    cutbacks_total: int
    previous: tuple | None  # (State, lam) or None
    step_start_state: State
    f_ext_prev: np.ndarray
    parameters_prev: dict
    result: SolveResult
    time_offset: int
    resumable: bool = True


def _starting_result(element_sets, dofmap: DofMap, state0: State, resume: SolveResult | None,
                     declared: dict) -> tuple[SolveResult, int]:
    """The result before the first step (zero load at `state0`, or where `resume` ended) and
    the pseudo-time the steps' records count from.

    A parameter `resume` does not carry (no element set of that history took it) starts at its
    step default, where every step of that history would have left it.
    """
    n = dofmap.n_dofs
    if resume is None:
        load = {name: float(p.initial) for name, p in declared.items()}
        return SolveResult(state0.copy(), [], dofmap, list(element_sets), load, np.zeros(n), np.zeros(n), {}, []), 0
    load = {name: float(resume.load.get(name, p.step_default)) for name, p in declared.items()}
    active = {k: {node: (None if v is None else v.copy()) for node, v in d.items()}
              for k, d in resume.contact_active.items()}
    result = SolveResult(resume.state.copy(), [], dofmap, list(element_sets), load, resume.f_ext.copy(),
                         resume.residual.copy(), active, [])
    result.constrained_dofs = resume.constrained_dofs
    result.contact_planes = dict(resume.contact_planes)
    result.deformation_gradient = np.array(resume.deformation_gradient, float)
    time_offset = int(round(resume.increments[-1]["time"])) if resume.increments else 0
    return result, time_offset


class _History:
    """One `solve`: the evaluator, the linear solver, and the costs spent so far."""

    def __init__(self, element_sets, dofmap: DofMap, opt: SolverOptions, stabilization, on_increment,
                 on_checkpoint=None, periodic: PeriodicConstraints | None = None):
        self.opt = opt
        self.on_checkpoint = on_checkpoint
        self.log = opt.log or (lambda msg: None)
        self.wall0 = time.perf_counter()
        self.element_sets = list(element_sets)
        self.stabilization = PseudoViscousStabilization.from_option(stabilization, dofmap.n_nodes)
        numerical = [] if self.stabilization is None else [self.stabilization]
        self.periodic = periodic
        self.ev = _Evaluator(self.element_sets + numerical, dofmap, periodic)
        self.solver = make_linear_solver(opt.linear_solver)
        self.dofmap = dofmap
        self.declared = declared_load_parameters(self.element_sets)
        self.on_increment = on_increment
        self.time_linear_s = 0.0

    def run(self, state0: State, steps: list, resume: SolveResult | None, restart: Checkpoint | None = None) -> SolveResult:
        _check_parameters(steps, self.declared)
        result, time_offset = _starting_result(self.element_sets, self.dofmap, state0, resume, self.declared)
        state, f_ext_prev, parameters_prev = result.state, result.f_ext, dict(result.load)
        first = 0
        if restart is not None:
            if not restart.resumable:
                raise ValueError("this checkpoint is of a step with plates or provisional supports, whose active sets "
                                 "it does not hold: run the history again from its start")
            first, time_offset = restart.step_index, restart.time_offset
            result = restart.result
            result.element_sets = list(self.element_sets)
            state, f_ext_prev, parameters_prev = restart.step_start_state, restart.f_ext_prev, dict(restart.parameters_prev)
        for step_index, step in enumerate(steps):
            if step_index < first:
                continue
            loads = _step_loads(step, state, self.dofmap, f_ext_prev, parameters_prev, self.declared,
                                self.periodic, result.deformation_gradient - np.eye(3))
            constraints = _step_constraints(step, result, self.opt)
            for constraint in constraints:
                constraint.start_step(state)
            again = restart if restart is not None and step_index == first else None
            self._step_start = (state, f_ext_prev, parameters_prev, time_offset)
            state = self._run_step(step, step_index, time_offset, loads, constraints, state, result, again)
            result.provisional_supports += [{"step": step.name, "dofs": c.dofs.tolist(), "reaction_max_pN": c.reaction_max_pN,
                                             "held_passes": c.held_passes} for c in constraints
                                            if isinstance(c, ProvisionalSupport)]
            f_ext_prev, parameters_prev = loads.f_ext_end, loads.parameters_end
        self._finish(result)
        return result

    def _cost_mark(self) -> dict:
        """Cost counters now, for a record's costs since the last converged increment."""
        return {"assembly_s": self.ev.time_assembly_s, "linear_solve_s": self.time_linear_s,
                "factorisations": getattr(self.solver, "factorisations", 0) or 0,
                "double_fallbacks": getattr(self.solver, "double_fallbacks", 0) or 0, "cutbacks": 0}

    def _run_step(self, step: LoadStep, step_index: int, time_offset: int, loads: _StepLoads, constraints: list,
                  state: State, result: SolveResult, restart: Checkpoint | None = None) -> State:
        """The increments of one step, cut back on failure and grown after easy ones; from the
        checkpoint `restart` where given."""
        opt = self.opt
        lam = 0.0
        dlam = 1.0 / max(1, step.n_increments)
        dlam_max = step.max_increment or min(1.0, opt.max_increment_factor / max(1, step.n_increments))
        cutbacks_total = 0
        mark = self._cost_mark()
        previous = None  # (state, lam) where the step's last converged increment started
        if restart is not None:
            lam, dlam, cutbacks_total, previous = restart.lam, restart.dlam, restart.cutbacks_total, restart.previous
            state = restart.result.state
        while lam < 1.0 - 1e-12:
            dlam = min(dlam, 1.0 - lam)
            lam_new = lam + dlam
            t_inc = time.perf_counter()
            self.ev.start_increment(state)
            for constraint in constraints:
                constraint.start_increment()
            start = self._first_iterate(state, lam, lam_new, previous)
            predicted = start is not state
            if self.periodic is not None:  # the periodic offsets at lam_new, by an affine motion
                reached = lam_new if predicted else lam  # the secant predictor is at lam_new already
                moved = loads.displacement_gradient_at(lam_new) - loads.displacement_gradient_at(reached)
                if np.any(moved != 0.0):
                    start = self.periodic.moved_affinely(start, moved)
            outcome = _solve_increment(self.ev, self.solver, start, loads, constraints, lam_new, opt)
            outcome.predicted = predicted
            self.time_linear_s += outcome.time_linear_s
            if not outcome.ok:
                cutbacks_total += 1
                mark["cutbacks"] += 1
                self.log(f"step {step.name!r} increment lam {lam:.5f} -> {lam_new:.5f} failed: {outcome.reason}; "
                         "cutting back")
                for constraint in constraints:
                    constraint.restore()
                dlam *= 0.5
                if dlam < step.min_increment:
                    self._give_up(step, step_index, lam, lam_new, cutbacks_total, outcome, state, result)
                continue
            previous = (state, lam)
            state = outcome.state
            lam = lam_new
            rec = self._record(step, time_offset + step_index, lam, outcome, cutbacks_total, mark, t_inc, state, result)
            result.deformation_gradient = np.eye(3) + loads.displacement_gradient_at(lam)
            mark = self._cost_mark()
            self._accept(rec, outcome, loads.load_at(lam), state, result)
            dlam = _next_increment(dlam, outcome, opt, dlam_max, step.min_increment)
            if self.on_checkpoint is not None:
                start_state, f_ext_prev, parameters_prev, offset = self._step_start
                self.on_checkpoint(Checkpoint(step_index, lam, dlam, cutbacks_total, previous, start_state, f_ext_prev,
                                              dict(parameters_prev), result, offset, resumable=not constraints))
        return state

    def _first_iterate(self, state: State, lam: float, lam_new: float, previous: tuple | None) -> State:
        """Where Newton starts the increment lam -> lam_new (`SolverOptions.predictor`): the
        converged `state`, or with "secant" that state extrapolated along the step's last
        converged increment (`previous`: its start state and load fraction), u + (lam_new - lam)
        / (lam - lam_prev) (u - u_prev), if admissible.  Only the first iterate changes: the
        increment's equations (and the stabilisation's reference, the converged state) do not."""
        if self.opt.predictor == "none" or previous is None:
            return state
        state_prev, lam_prev = previous
        predicted = state.extrapolated(state_prev, (lam_new - lam) / (lam - lam_prev))
        return predicted if self.ev.admissible(predicted) else state

    def _record(self, step: LoadStep, step_index: int, lam: float, outcome: IncrementOutcome, cutbacks_total: int,
                mark: dict, t_inc: float, state: State, result: SolveResult) -> dict:
        """The record of a converged increment (`SolveResult.increments`)."""
        now = self._cost_mark()
        return {
            "step": step.name, "step_index": step_index, "load_fraction": lam,
            "time": step_index + lam,
            "iterations": outcome.iterations, "residual_history_pN": outcome.residual_history_pN,
            "active_set_passes": outcome.passes, "contact_updates_in_newton": outcome.updates_in_newton,
            "bonded_joins": outcome.bonded_joins,
            "cutbacks": cutbacks_total,
            "predicted": outcome.predicted,  # Newton started from the secant predictor
            "contact_penetration_max_um": outcome.contact_penetration_max_um,  # penalty plates
            "active_contacts": {k: len(v) for k, v in result.contact_active.items()},
            "wall_time_s": time.perf_counter() - t_inc,
            "stabilization_force_max_pN": self._stabilization_force_max_pN(state),
            # since the previous converged increment, its cut-back attempts included
            "cutbacks_before": mark["cutbacks"],
            "assembly_s": now["assembly_s"] - mark["assembly_s"],
            "linear_solve_s": now["linear_solve_s"] - mark["linear_solve_s"],
            "factorisations": now["factorisations"] - mark["factorisations"],
            # "pardiso-single": matrices factorised again in double precision (refinement stalled)
            "double_fallbacks": now["double_fallbacks"] - mark["double_fallbacks"],
        }

    def _stabilization_force_max_pN(self, state: State) -> float:
        forces = np.zeros(0) if self.stabilization is None else self.stabilization.force_pN(state)
        return float(np.abs(forces).max(initial=0.0))

    def _accept(self, rec: dict, outcome: IncrementOutcome, load: dict, state: State, result: SolveResult):
        """A converged increment becomes the result's last state."""
        result.residual = outcome.residual_vector
        result.constrained_dofs = outcome.constrained_dofs
        result.f_ext = outcome.f_ext
        result.load = load
        result.state = state
        result.increments.append(rec)
        if self.opt.keep_states:
            result.states.append(state.copy())
        updates = (f" ({rec['contact_updates_in_newton']} contact-set changes inside Newton)"
                   if rec["contact_updates_in_newton"] else "")
        self.log(f"step {rec['step']!r} lam {rec['load_fraction']:.5f}: {rec['iterations']} iterations{updates}, "
                 "residuals " + " ".join(f"{r:.2e}" for r in rec["residual_history_pN"]))
        if self.on_increment is not None:
            self.on_increment(rec, state, result)

    def _give_up(self, step: LoadStep, step_index: int, lam: float, lam_new: float, cutbacks_total: int,
                 outcome: IncrementOutcome, state: State, result: SolveResult):
        """Raise `SolverError` with the last converged state in `result`."""
        result.state = state
        result.wall_time_s = time.perf_counter() - self.wall0
        msg = (f"step {step_index + 1} ({step.name!r}) did not converge at load fraction {lam_new:.4f} "
               f"(last converged {lam:.4f}) after {cutbacks_total} cut-backs; increment fell below "
               f"{step.min_increment:g}; last failure: {outcome.reason}; last residual "
               f"{outcome.residual_pN:.3e} pN.")
        self.log(msg)
        raise SolverError(msg, step.name, lam, outcome.residual_pN, result)

    def _finish(self, result: SolveResult):
        solver = self.solver
        result.wall_time_s = time.perf_counter() - self.wall0
        result.complete = True
        if hasattr(solver, "krylov_solves"):
            self.log(f"linear solver {solver.name}: {solver.solves} solves, {solver.factorisations} factorisations, "
                     f"{solver.krylov_solves} by GMRES on an earlier factorisation "
                     f"({solver.krylov_iterations} GMRES iterations)")
        if hasattr(solver, "double_fallbacks"):
            self.log(f"linear solver {solver.name}: {solver.solves} solves, {solver.refinement_steps} refinement steps, "
                     f"{solver.double_fallbacks} matrices factorised again in double precision")
        result.timing = {"assembly_s": self.ev.time_assembly_s, "linear_solve_s": self.time_linear_s,
                         "total_s": result.wall_time_s, "linear_solves": getattr(solver, "solves", None),
                         "factorisations": getattr(solver, "factorisations", None)}


# --- one increment ------------------------------------------------------------------------------
def _solve_increment(ev: _Evaluator, solver, state0: State, loads: _StepLoads, constraints: list, lam: float,
                     opt: SolverOptions) -> IncrementOutcome:
    """Newton iterations (inside an active-set loop) for one increment, to load fraction `lam`."""
    increment = _Increment(ev, solver, loads, constraints, lam, opt)
    try:
        return increment.run(state0)
    except _IncrementFailed as failure:
        return IncrementOutcome(ok=False, reason=failure.reason, time_linear_s=increment.time_linear_s,
                                residual_pN=failure.residual_pN)


@dataclass
class _Prescribed:
    """The constrained DOFs of a Newton pass and the displacements still to impose on them."""

    dofs: np.ndarray
    mask: np.ndarray  # (n,) bool
    du_um: np.ndarray  # target - current value; 0 for rotations (prescribed rotations are clamps)

    @property
    def pending(self) -> bool:
        """A prescribed move still to impose (e.g. a node activated inside Newton)."""
        return bool(np.any(self.du_um != 0.0))


class _Increment:
    """The Newton passes of one increment: the load at `lam`, and what its iterations spent.

    The contact set changes in two places.  Nodes that an iterate pushes through a plate are
    activated after every iterate (`activate`).  Releases (`settle`: a frictionless plate that
    pulls lets go) are decided, with `SolverOptions.contact_update`:

    - "passes": after a converged Newton pass only; if the set changed, a new pass starts;
    - "in_newton": also at every Newton iterate whose free residual is at most
      `contact_update_rtol` F_ref + atol_pN (F_ref as in the convergence test) and that has no
      prescribed move pending, without restarting the pass (a semi-smooth, primal-dual
      active-set update, `update`: its releases are tentative until the pass converges, see
      `PlaneContacts.update`); the iterate in which the set changed is never converged, the
      iteration budget and the energy criterion start again from it.  After
      `contact_update_max_in_newton` such changes in one increment (cycling) the increment
      goes on with passes only; with `contact_update_on_cycle` "passes" also as soon as a
      change would leave a set that an earlier change of the increment left (the set cycles:
      a node released while pulling comes back through the plate, and again).  The converged
      pass is confirmed by `settle` as with "passes", so both end on the same complementarity
      conditions.
    """

    def __init__(self, ev: _Evaluator, solver, loads: _StepLoads, constraints: list, lam: float,
                 opt: SolverOptions):
        self.ev, self.solver, self.opt = ev, solver, opt
        self.loads, self.constraints, self.lam = loads, constraints, lam
        self.load = loads.load_at(lam)
        self.f_ext = loads.f_ext_at(lam)
        # constraint sets that exert forces (penalty plates) rather than prescribe DOFs
        self.force_sets = [c for c in constraints if hasattr(c, "forces")]
        self.history: list = []  # |R_free| of every iterate of every pass (pN)
        self.iterations = 0
        self.updates_in_newton = 0  # contact-set changes made inside Newton ("in_newton")
        self.left_in_newton: set = set()  # the contact sets those changes left (active_signature)
        self.time_linear_s = 0.0

    def run(self, state: State) -> IncrementOutcome:
        opt = self.opt
        # With contact, the passes that still revise the active set are converged loosely
        # (rtol = contact_pass_rtol); once a pass leaves the set unchanged, Newton goes on to the
        # full tolerance with that set.
        loose = bool(self.constraints) and opt.contact_pass_rtol > opt.rtol
        for pass_no in range(opt.max_active_set_passes):
            state, r, prescribed = self._newton_pass(state, loose)
            changed = any([constraint.settle(self.lam, state, r) for constraint in self.constraints])
            if not changed and loose:
                loose = False  # the set has settled: converge fully with it
                continue
            if not changed:
                touching = [c.touching_dofs() for c in self.force_sets]
                return IncrementOutcome(ok=True, time_linear_s=self.time_linear_s, residual_pN=self.history[-1],
                                        state=state, iterations=self.iterations, residual_history_pN=self.history,
                                        passes=pass_no + 1, updates_in_newton=self.updates_in_newton,
                                        bonded_joins=sum(c.bonded_joins() for c in self.constraints
                                                         if hasattr(c, "bonded_joins")),
                                        residual_vector=r, f_ext=self.f_ext,
                                        constrained_dofs=np.concatenate([prescribed.dofs, *touching]),
                                        contact_penetration_max_um=max(
                                            [c.penetration_max_um for c in self.force_sets], default=0.0))
        raise _IncrementFailed(f"contact active set did not settle in {opt.max_active_set_passes} passes",
                               self.history[-1] if self.history else np.nan)

    def _evaluate(self, state: State) -> tuple:
        """(f_int - f_ext, the forces f_c of the force-exerting constraint sets, |f_int|_abs,
        the tangent data with their stiffness -df_c/du on its diagonal); Newton's equations
        are f_int - f_ext - f_c = 0."""
        f_int, f_abs, data = self.ev.evaluate(state, self.load)
        if self.force_sets:  # the body's own parts, for `_consistent_status`
            self._body = (state, f_int - self.f_ext, data.copy())
        for constraint in self.force_sets:
            if not constraint.calibrated:  # the step's first evaluation, where the step starts
                constraint.calibrate(data[self.ev.pattern.diagonal_position])
                if self.opt.log:
                    self.opt.log("contact penalty k: " + ", ".join(
                        f"{p.name} {k:.4g} pN/um" for p, k in zip(constraint.planes, constraint.stiffness_pN_per_um)))
        f_c = self._add_contact_terms(state, data)
        return f_int - self.f_ext, f_c, f_abs, data

    def _add_contact_terms(self, state: State, data: np.ndarray, statuses: list | None = None) -> np.ndarray:
        """The forces f_c of the force-exerting constraint sets at `state` (with `statuses`, for
        those contact statuses taken as given); their stiffness is added to the diagonal of the
        tangent `data` in place."""
        f_c = np.zeros(self.ev.n)
        for k, constraint in enumerate(self.force_sets):
            status = None if statuses is None else statuses[k]
            dofs, force, stiffness = constraint.forces(self.lam, state, status)
            np.add.at(f_c, dofs, force)
            np.add.at(data, self.ev.pattern.diagonal_position[dofs], stiffness)
        return f_c

    def _consistent_status(self, state: State, du: np.ndarray, prescribed: _Prescribed, res: float, tol: float,
                           body: tuple) -> np.ndarray:
        """For the penalty plates, when the line search found no better state along the Newton
        direction du: a direction whose contact status is the one its own step reaches (a
        primal-dual active-set step, Hintermueller, Ito & Kunisch, SIAM J. Optim. 13, 2002).
        While the state after the full step would change which nodes the plates push, solve
        again with the tangent and the linearised forces of the status it predicts, at most
        `contact_status_rounds` times; `du` itself if nothing changes.  Without it a node just
        off a plate, whose tangent has no contact stiffness, is sent through it by the step,
        the line search finds nothing better, and Newton cycles (`benchmarks/RESULTS.md`,
        section 12).  `body`: (state, f_int - f_ext, tangent data) of the body alone.  Only
        the direction changes; the residual and the convergence test are the force law's."""
        if self.opt.contact_status_rounds <= 0:
            return du
        body_state, r_body, data_body = body
        if body_state is not state:
            raise RuntimeError("the body's evaluation is not that of the current iterate")
        used = [c.status(self.lam, state) for c in self.force_sets]
        for _ in range(self.opt.contact_status_rounds):
            trial = state.updated(du)
            predicted = [c.status(self.lam, trial) for c in self.force_sets]
            if all(np.array_equal(a, b) for a, b in zip(used, predicted)):
                break
            data = data_body.copy()
            f_c = self._add_contact_terms(state, data, predicted)
            du = self._correction(data, np.where(prescribed.mask, 0.0, r_body - f_c), prescribed, res, tol)
            used = predicted
        return du

    def _prescribed(self, state: State) -> _Prescribed:
        dofs, values = _targets(self.loads, self.constraints, self.lam, state)
        if self.ev.periodic is not None and self.ev.slave_mask[dofs[self.loads.dirichlet_dofs.size:]].any():
            self.ev.periodic.check_not_prescribed(dofs, "a plate (or a provisional support)")
        mask = np.zeros(self.ev.n, dtype=bool)
        mask[dofs] = True
        du = values - _current_dof_values(state, dofs)
        du[dofs >= state.x0_um.size] = 0.0  # prescribed rotations are clamps (checked in _step_loads)
        return _Prescribed(dofs, mask, du)

    def _newton_pass(self, state: State, loose: bool) -> tuple[State, np.ndarray, _Prescribed]:
        """Newton iterations with the constraint sets as they are (but for nodes they activate
        on the way and, with contact_update "in_newton", for releases near convergence, see the
        class docstring); (state, residual f_int - f_ext, prescribed DOFs) once converged."""
        opt = self.opt
        rtol = opt.contact_pass_rtol if loose else opt.rtol
        prescribed = self._prescribed(state)
        last_du_ok = False
        first_work, last_work = 0.0, np.inf  # |du . R| of the first and the last correction
        cached = None  # evaluation of the state accepted by the line search
        solved_with = None  # the prescribed DOFs of the last linear solve (for correction_estimate)
        it = 0  # iterations since the pass started or the contact set last changed inside it
        while it < opt.max_iterations:
            r, f_c, f_abs, data = cached if cached is not None else self._evaluate(state)
            cached = None
            if not np.all(np.isfinite(r)) or not np.all(np.isfinite(data)):
                raise _IncrementFailed("non-finite residual or tangent")
            r_free, f_ref, res = self._free_residual(r, f_c, f_abs, prescribed)
            tol = rtol * f_ref + opt.atol_pN
            self.history.append(res)
            if self._update_in_newton(state, r, prescribed, res, f_ref):
                # the set changed in this iterate: Newton goes on from here with the new set
                prescribed = self._prescribed(state)
                r_free, f_ref, res = self._free_residual(r, f_c, f_abs, prescribed)
                tol = rtol * f_ref + opt.atol_pN
                self.history.append(res)
                it, last_du_ok = 0, False
                first_work, last_work = 0.0, np.inf
            # a prescribed move still to impose is never converged
            elif not prescribed.pending and res <= tol and (it == 0 or last_du_ok or last_work <= opt.etol * first_work
                                                            or self._next_correction_small(state, r_free, prescribed,
                                                                                           solved_with)):
                return state, r, prescribed
            elif not prescribed.pending and it > 0 and (res <= 1e-3 * tol or (loose and res <= tol)):
                return state, r, prescribed
            body = self._body if self.force_sets else None  # the body's own evaluation at `state`
            du = self._correction(data, r_free, prescribed, res, tol)
            solved_with = prescribed
            pending_du = prescribed.du_um
            prescribed.du_um = np.zeros_like(pending_du)

            def searched(du, first_iteration):
                """The line search along du, and the work |du . R| it starts from (energy criterion)."""
                nonlocal first_work, last_work
                du_free = np.where(prescribed.mask, 0.0, du)
                last_work = slope0 = abs(float(du_free @ r_free))
                first_work = max(first_work, slope0)
                return self._line_search(state, du, du_free, slope0, prescribed, res, tol, first_iteration)

            alpha, trial, cached, accepted = searched(du, it == 0)
            if not accepted and self.force_sets:
                # no better state along du: solve again with the contact status the step predicts
                prescribed.du_um = pending_du
                du_status = self._consistent_status(state, du, prescribed, res, tol, body)
                prescribed.du_um = np.zeros_like(pending_du)
                if du_status is not du:
                    du = du_status
                    alpha, trial, cached, _ = searched(du, False)
            state = trial
            self.iterations += 1
            it += 1
            last_du_ok = self._meets_increment_test(state, alpha * du)
            # nodes that penetrate a plate join the active set at once (inside Newton), so a
            # pass does not have to converge with them off the plate first
            if any([constraint.activate(self.lam, state) for constraint in self.constraints]):
                prescribed = self._prescribed(state)
                last_du_ok = False
        raise _IncrementFailed(self._no_convergence_reason(state, du, r_free, tol), self.history[-1])

    def _next_correction_small(self, state: State, r_free: np.ndarray, prescribed: _Prescribed,
                               solved_with: _Prescribed | None) -> bool:
        """With correction_estimate: whether the next Newton correction, estimated with the last
        factorisation (K_old du = -R_free, one triangular solve), meets utol; only while the
        prescribed DOFs are those of that solve and the solver holds that factorisation."""
        estimate = getattr(self.solver, "solve_with_last_factor", None)
        if not self.opt.correction_estimate or estimate is None or solved_with is not prescribed:
            return False
        du = estimate(-r_free)
        if du is None or not np.all(np.isfinite(du)):
            return False
        return self._meets_increment_test(state, du)

    def _meets_increment_test(self, state: State, du: np.ndarray) -> bool:
        """The increment test: ||du|| <= utol max(||u||, length_scale_um) (um)."""
        return bool(np.linalg.norm(du) <= self.opt.utol * max(np.linalg.norm(state.u_um), self.opt.length_scale_um))

    def _free_residual(self, r: np.ndarray, f_c: np.ndarray, f_abs: np.ndarray,
                       prescribed: _Prescribed) -> tuple[np.ndarray, float, float]:
        """(R = f_int - f_ext - f_c on the free DOFs, the force scale F_ref of the convergence
        test (pN), |R_free| (pN)); the penalty plates' forces f_c count as reactions in F_ref."""
        r_free = np.where(prescribed.mask, 0.0, r - f_c)
        f_ref = max(np.linalg.norm(np.where(prescribed.mask, r, 0.0)) + np.linalg.norm(f_c) + np.linalg.norm(self.f_ext),
                    np.linalg.norm(f_abs))
        return r_free, f_ref, float(np.linalg.norm(r_free))

    def _update_in_newton(self, state: State, r: np.ndarray, prescribed: _Prescribed, res_pN: float,
                          f_ref_pN: float) -> bool:
        """With contact_update "in_newton": let the constraint sets revise themselves (`update`:
        release what a plate pulls, activate what penetrates) at this iterate, if its free
        residual is at most contact_update_rtol F_ref + atol_pN, no prescribed move is pending
        (the reactions are then those of the current set) and the increment has changes left;
        True if the set changed."""
        opt = self.opt
        if (opt.contact_update != "in_newton" or not self.constraints or prescribed.pending
                or self.updates_in_newton >= opt.contact_update_max_in_newton
                or res_pN > opt.contact_update_rtol * f_ref_pN + opt.atol_pN):
            return False
        before = tuple(constraint.active_signature() for constraint in self.constraints)
        if opt.contact_update_on_cycle == "passes" and before in self.left_in_newton:
            return False  # the set cycles: the increment goes on with passes, as at the cap
        if not any([constraint.update(self.lam, state, r) for constraint in self.constraints]):
            return False
        self.left_in_newton.add(before)
        self.updates_in_newton += 1
        return True

    def _correction(self, data: np.ndarray, r_free: np.ndarray, prescribed: _Prescribed, res: float,
                    tol: float) -> np.ndarray:
        """du from K du = -r on free DOFs, du = du_c on constrained ones; with linear_forcing
        eta > 0 solved only to ||K du + r|| <= min(max(eta ||b||, tol / 10), ||b|| / 10)
        (SolverOptions), tol the Newton tolerance (pN)."""
        ev = self.ev
        diag = np.abs(data[ev.pattern.diagonal_position]).mean() or 1.0
        rhs = -r_free
        if prescribed.pending:
            moved = np.zeros(ev.n)
            moved[prescribed.dofs] = prescribed.du_um
            rhs -= np.where(prescribed.mask, 0.0, ev.pattern.matrix(data) @ moved)
        rhs[prescribed.dofs] = diag * prescribed.du_um
        rhs[ev.slave_mask] = 0.0  # periodic slaves: empty rows of the reduced system, filled by `expand`
        mod = ev.pattern.dirichlet_data(data, prescribed.mask | ev.slave_mask, diag)
        rtol = None
        if self.opt.linear_forcing > 0.0:
            b_norm = max(float(np.linalg.norm(rhs)), 1e-300)
            rtol = min(max(self.opt.linear_forcing, 0.1 * tol / b_norm), 0.1)
        t0 = time.perf_counter()
        try:
            du = self.solver.solve(ev.pattern, mod, rhs, rtol=rtol)
        except LinearSolverError as exc:
            raise _IncrementFailed(str(exc), res) from None
        self.time_linear_s += time.perf_counter() - t0
        du[prescribed.dofs] = prescribed.du_um
        return du if ev.periodic is None else ev.periodic.expand(du)

    def _line_search(self, state: State, du: np.ndarray, du_free: np.ndarray, slope0: float, prescribed: _Prescribed,
                     res: float, tol: float, first_iteration: bool) -> tuple[float, State, tuple | None, bool]:
        """(alpha, the accepted state, its evaluation if made, whether a step met the test
        below: False when the last halving was taken for want of one), backing off
        inadmissible states.

        A step is accepted when it lowers the residual norm or the slope du . R (Crisfield's
        energy criterion: the residual norm of slender beams rises in the first iterate
        although Newton converges).  A partial step is completed on the prescribed DOFs.
        """
        opt, ev = self.opt, self.ev
        alpha, trial, cached, accepted = 1.0, None, None, True
        for ls in range(opt.max_line_search + 1):
            cand = state.updated(alpha * du)
            if ev.admissible(cand):
                if ls == opt.max_line_search or first_iteration:
                    trial, accepted = cand, first_iteration
                    break
                evaluated = self._evaluate(cand)
                r_vec = np.where(prescribed.mask, 0.0, evaluated[0] - evaluated[1])
                r_try = np.linalg.norm(r_vec)
                if np.isfinite(r_try) and (r_try <= max(res, tol)
                                           or abs(float(du_free @ r_vec)) <= opt.line_search_slope * slope0):
                    trial, cached = cand, evaluated
                    break
            alpha *= 0.5
        if trial is None:
            raise _IncrementFailed("inadmissible state (inverted element or NaN) even after line search", res)
        if alpha < 1.0 and any(du[prescribed.dofs] != 0):
            # a partial step must not leave prescribed DOFs off their targets
            rest = np.where(prescribed.mask, (1.0 - alpha) * du, 0.0)
            trial = trial.updated(rest if ev.periodic is None else ev.periodic.expand(rest))
            cached = None
            if not ev.admissible(trial):
                raise _IncrementFailed("inadmissible state while imposing prescribed displacements", res)
        return alpha, trial, cached, accepted

    def _no_convergence_reason(self, state: State, du: np.ndarray, r_free: np.ndarray, tol: float) -> str:
        worst = int(np.argmax(np.abs(du)))
        where = (f"node {worst // 3} ({'xyz'[worst % 3]})" if worst < 3 * state.x0_um.shape[0]
                 else f"rotation DOF {worst}")
        return (f"no convergence in {self.opt.max_iterations} iterations "
                f"(residual {self.history[-1]:.3e} pN, tolerance {tol:.3e} pN; last correction "
                f"{np.linalg.norm(du):.2e} um, largest at {where}; worst residual at "
                f"node {int(np.argmax(np.abs(r_free))) // 3})")
