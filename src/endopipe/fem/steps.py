"""Load-history data of the Newton solver: load steps, their boundary data, options and result.

A load history is a list of `LoadStep`s.  Within a step a load fraction lam runs from 0 to 1 in
increments; every quantity of the step is ramped linearly in lam from its value at the end of
the previous step to the step's own value, q(lam) = q_start + lam (q_end - q_start):

- `Dirichlet(dofs, values)`: prescribed total displacements (um) at the end of the step.  A DOF
  prescribed now but free before ramps from its current displacement.  With
  `from_step_start=True` the values are displacements over the step, added to where the step
  starts (0 holds a DOF where an earlier step left it).  For rotational DOFs the
  values are spatial rotation increments over the step (0 = clamped).  DOFs not listed are free.
- `NodalForce(dofs, values)`: external nodal forces (pN); the external force vector at the end
  of a step is exactly the sum of the step's `NodalForce`s (unlisted forces ramp to zero).
- `parameters`: named load-step scalars of the element sets (`LoadParameter`s of
  `endopipe.fem.elements`), e.g. the trusses' "prestrain_scale", which multiplies every
  prestrain eps0.  A parameter the step does not name ramps to the default its element family
  declares (prestrain_scale: 1); before the first step it has its family's initial value
  (prestrain_scale: 0), so a first step ramps the prestress in.
- `contacts`: `endopipe.fem.contact.RigidPlane`s, rigid plates normal to a coordinate axis,
  moving linearly over the step, in contact with a set of candidate nodes through an active set
  (or, for frictionless plates with `SolverOptions.contact` "penalty", a penalty spring).
- `provisional_supports`: (dofs, plane names) pairs, DOFs held where the step starts until the
  bonded plates named tie three non-collinear nodes (`endopipe.fem.contact.ProvisionalSupport`).
- `deformation_gradient`: the macroscopic F of the periodic constraints
  (`endopipe.fem.periodic`), u_slave = u_master + (F - I) a, at the end of the step; a step that
  names none ramps back to the identity.

The algorithm that runs a history is `endopipe.fem.newton.solve`; it returns a `SolveResult`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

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


@dataclass
class LoadStep:
    name: str
    dirichlet: list = field(default_factory=list)
    forces: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    # (dofs, plane names): DOFs held until the step's bonded plates hold the body
    provisional_supports: list = field(default_factory=list)
    parameters: dict = field(default_factory=dict)  # parameter name -> value at the end of the step
    # (3, 3) macroscopic F of the periodic constraints (endopipe.fem.periodic) at the end of the
    # step; None: the identity (like a force the step does not name, it ramps back to it)
    deformation_gradient: np.ndarray | None = None
    n_increments: int = 10
    max_increment: float | None = None  # fraction of the step; default SolverOptions.max_increment_factor / n_increments
    min_increment: float = 1e-4


CONTACT_FORMULATIONS = ("active_set", "penalty", "augmented_lagrangian")  # SolverOptions.contact
CONTACT_UPDATES = ("passes", "in_newton")  # SolverOptions.contact_update
CONTACT_CYCLE_RULES = ("passes", "cap")  # SolverOptions.contact_update_on_cycle
PREDICTORS = ("none", "secant")  # SolverOptions.predictor


@dataclass
class SolverOptions:
    rtol: float = 1e-6
    atol_pN: float = 1e-6  # force floor: round-off of a stress-free state is ~1e-9 pN
    utol: float = 1e-6
    etol: float = 1e-6  # energy criterion |du . R| <= etol x the increment's largest, for floppy modes
    max_iterations: int = 25
    max_line_search: int = 5
    line_search_slope: float = 0.8  # accept if |du . R(trial)| <= this x |du . R(current)|
    # increment control (endopipe.fem.newton._History._run_step), on the Newton iterations per
    # contact set of the last converged increment: at most easy_iterations, the next increment
    # grows by `growth`; at least hard_iterations (0: off), it shrinks by 1 / growth, before a
    # cut-back is needed; never above max_increment_factor / n_increments of a step that sets
    # no max_increment; with grow_after_bonding False, an increment in which nodes were tied to
    # a bonded plate is never easy (where a node is tied depends on the increments)
    easy_iterations: int = 4
    hard_iterations: int = 0
    growth: float = 1.5
    max_increment_factor: float = 2.0
    grow_after_bonding: bool = True
    max_active_set_passes: int = 30
    # frictionless plates: "active_set", a penetrating node's axis displacement is prescribed
    # (endopipe.fem.contact.PlaneContacts); "penalty", it is pushed back by a spring k =
    # contact_penalty_factor x the mean normal diagonal stiffness of the plate's candidate
    # nodes where the step starts; "augmented_lagrangian", the same with multipliers updated
    # in passes until they change by less than k contact_penetration_tol_um
    # (endopipe.fem.contact.PenaltyPlanes; held and bonded plates stay active sets)
    contact: str = "active_set"
    contact_penalty_factor: float = 100.0
    contact_penalty_smoothing_um: float = 0.0  # width of the C1 rounding of the penalty's kink
    contact_penetration_tol_um: float = 1.0e-4
    # penalty plates: when the line search finds no better state along a Newton direction, it
    # is solved again with the contact status its step predicts, at most this many times (0: off)
    contact_status_rounds: int = 10
    contact_tol_um: float = 1e-9
    contact_reactivation_um: float = 1e-4
    contact_releases_per_increment: int = 1  # releases of a node activated in the same increment (0: none)
    contact_pass_rtol: float = 1e-6  # residual rtol of active-set passes before the set settles (<= rtol: off)
    # when the contact set changes (endopipe.fem.newton._Increment): "passes", after a converged
    # Newton pass only (releases) and after every iterate (activations); "in_newton", releases
    # also at Newton iterates with |R_free| <= contact_update_rtol F_ref + atol_pN, without
    # restarting the pass, at most contact_update_max_in_newton times per increment
    contact_update: str = "in_newton"
    contact_update_rtol: float = 1e-3
    contact_update_max_in_newton: int = 10
    # an in-Newton change that would leave a contact set the increment has already left once
    # inside Newton (the set cycles): "passes", none is made and the increment goes on with
    # passes from there, as at the cap; "cap", changes go on until contact_update_max_in_newton
    contact_update_on_cycle: str = "cap"
    linear_solver: str = "pardiso-single"
    # inexact Newton (Dembo, Eisenstat & Steihaug, SIAM J. Numer. Anal. 19, 1982): 0, every
    # Newton direction is solved to the linear solver's full accuracy; eta > 0, to
    # ||K du + R|| <= min(max(eta ||b||, 0.1 x the Newton tolerance), 0.1 ||b||) (b the right-hand
    # side), which the refined and Krylov solvers stop at (endopipe.fem.linsolve)
    linear_forcing: float = 0.0
    # an iterate whose residual meets the tolerance but whose last correction did not meet
    # utol: False, Newton takes another iteration; True, it is converged if the next correction,
    # estimated with the last factorisation (one triangular solve, no new one: the simplified
    # Newton correction, Deuflhard, Newton Methods for Nonlinear Problems, 2004, 2.1), meets utol
    correction_estimate: bool = False
    # the first Newton iterate of an increment: "none", the last converged state; "secant", that
    # state extrapolated along the step's last converged increment (State.extrapolated)
    predictor: str = "none"
    length_scale_um: float = 1.0
    keep_states: bool = False
    # (translational DOFs, c pN/um), see endopipe.fem.elements.stabilization
    stabilization: tuple | None = None
    log: object = None  # callable(str) for the solver log

    def __post_init__(self):
        if self.contact_update not in CONTACT_UPDATES:
            raise ValueError(f"SolverOptions.contact_update must be one of {', '.join(CONTACT_UPDATES)}, "
                             f"not {self.contact_update!r}")
        if self.contact not in CONTACT_FORMULATIONS:
            raise ValueError(f"SolverOptions.contact must be one of {', '.join(CONTACT_FORMULATIONS)}, "
                             f"not {self.contact!r}")
        if self.contact_update_on_cycle not in CONTACT_CYCLE_RULES:
            raise ValueError(f"SolverOptions.contact_update_on_cycle must be one of {', '.join(CONTACT_CYCLE_RULES)}, "
                             f"not {self.contact_update_on_cycle!r}")
        if not 0.0 <= self.linear_forcing < 1.0:
            raise ValueError(f"SolverOptions.linear_forcing must be >= 0 and < 1, not {self.linear_forcing!r}")
        if self.growth < 1.0 or self.max_increment_factor < 1.0:
            raise ValueError(f"SolverOptions.growth and max_increment_factor must be >= 1, not {self.growth!r} "
                             f"and {self.max_increment_factor!r}")
        if self.hard_iterations and self.hard_iterations <= self.easy_iterations:
            raise ValueError(f"SolverOptions.hard_iterations ({self.hard_iterations}) must be 0 (off) or larger "
                             f"than easy_iterations ({self.easy_iterations})")
        if self.predictor not in PREDICTORS:
            raise ValueError(f"SolverOptions.predictor must be one of {', '.join(PREDICTORS)}, not {self.predictor!r}")


@dataclass
class SolveResult:
    state: State
    increments: list
    dofmap: DofMap
    element_sets: list
    load: dict  # load-step parameters at the last converged increment, as the element sets get them
    f_ext: np.ndarray
    residual: np.ndarray  # f_int - f_ext at the last converged state (reactions on constrained DOFs)
    contact_active: dict  # plane name -> {node: tied displacement (3,) or None}
    states: list = field(default_factory=list)
    wall_time_s: float = 0.0
    complete: bool = False
    timing: dict = field(default_factory=dict)
    # DOFs prescribed (supports and plate contacts) in the last converged increment; None before any
    constrained_dofs: np.ndarray | None = None
    contact_planes: dict = field(default_factory=dict)  # plane name -> RigidPlane (its axis and mode)
    # per provisional support: step, dofs, its largest |reaction| at a converged pass while it
    # held (reaction_max_pN) and the number of those passes (held_passes)
    provisional_supports: list = field(default_factory=list)
    # the periodic constraints' macroscopic F at the last converged increment
    deformation_gradient: np.ndarray = field(default_factory=lambda: np.eye(3))

    def reaction(self, dofs) -> np.ndarray:
        """Support reactions (f_int - f_ext) at `dofs` in the final state (pN)."""
        return self.residual[np.asarray(dofs, dtype=np.int64)]
