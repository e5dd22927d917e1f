"""Rigid-plane contact: the plates, their active sets, and the forces they exert.

A `RigidPlane` is a plate normal to a coordinate axis, moving linearly over a load step; a
candidate node that penetrates it joins its active set, and then its displacement along the
axis is prescribed to follow the plate (with "bonded", all three).  `PlaneContacts` runs the
active sets of the plates of one step; Newton sees it only through the constraint protocol:

Protocol of a constraint set (duck-typed):

    start_step(state)
        at the start of a load step, with the state the step starts from.
    start_increment()
        at the start of every increment: remember what `restore` goes back to.
    restore()
        the increment failed and is cut back: undo what it changed.
    prescribed(lam, state, taken) -> (dofs, values_um)
        the DOFs it prescribes at load fraction lam and their total displacements (um),
        leaving out the DOFs in `taken` (a set of ints, which it extends by its own).
    activate(lam, state) -> bool
        after a Newton iterate: constrain what the iterate pushed through, at once, so that a
        pass does not have to converge without it first; True if its prescribed DOFs changed.
    settle(lam, state, residual) -> bool
        after a converged pass, with the residual r = f_int - f_ext (the reactions): activate
        and release; True if the set changed (Newton then runs another pass).
    update(lam, state, residual) -> bool
        at a Newton iterate near convergence (`SolverOptions.contact_update` "in_newton"): as
        `settle`, but its releases are tentative until a pass converges; True if the set
        changed (Newton then goes on with it in the same pass).
    active_signature() -> hashable
        the set as it stands, so that Newton recognises a set it has met before in the
        increment (`SolverOptions.contact_update_on_cycle`).

A constraint set may also contribute forces (`PenaltyPlanes`, `SolverOptions.contact`
"penalty", "augmented_lagrangian"):

    forces(lam, state) -> (dofs, force_pN, stiffness_pN_per_um)
        the forces f_c it exerts on the body at `dofs` and their stiffness -d f_c / du on
        the diagonal; Newton solves f_int - f_ext - f_c = 0.
    status(lam, state) -> bool array; forces(lam, state, status)
        which of those DOFs carry a force, and its forces and stiffness with a status taken
        as given (Newton's primal-dual active-set direction, `SolverOptions.contact_status_rounds`).
    calibrated, calibrate(tangent_diagonal)
        False until Newton has given it the diagonal of the body's tangent at the step's first
        evaluation (where the step starts), from which it scales its stiffness.
    touching_dofs() -> dofs
        the DOFs it acts on at the last `settle` (reported like prescribed ones).

Sign convention: the reaction r = f_int - f_ext at a contact DOF is the force the plate exerts
on the body; a plate with `side` s pushes where s r > 0 and pulls where s r < 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from endopipe.fem.steps import SolveResult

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


class PlaneContacts:
    """The rigid plates of one load step and their active sets: a constraint set (see above).

    `active_sets` (plane name -> {node: tied displacement (3,) for "bonded", else None}) holds
    the active sets across steps and is updated in place; `planes_by_name` records every plane
    of the step under its name.  Anti-cycling within one increment: see `settle`.
    """

    def __init__(self, planes, active_sets: dict, planes_by_name: dict, options):
        self.planes = list(planes)
        self.active_sets = active_sets
        self.opt = options
        for plane in self.planes:
            active_sets.setdefault(plane.name, {})
            planes_by_name[plane.name] = plane
        self._history: dict = {}
        self._tentative: dict = {}  # (plane, node) -> its history before a release in `update`
        self._backup: dict = {}

    # protocol -------------------------------------------------------------------------------
    def start_step(self, state) -> None:
        """Nodes touching a plate where the step starts are in contact from the first solve."""
        self._activate_penetrating(0.0, state, {}, touching=True)

    def start_increment(self) -> None:
        self._backup = {plane.name: dict(self.active_sets[plane.name]) for plane in self.planes}
        self._history = {}
        self._tentative = {}

    def restore(self) -> None:
        for name, saved in self._backup.items():
            self.active_sets[name] = saved

    def bonded_joins(self) -> int:
        """Nodes tied to a bonded plate since the increment started (a bonded node is never
        released, so the growth of those active sets)."""
        return sum(len(self.active_sets[p.name]) - len(self._backup[p.name])
                   for p in self.planes if p.mode == "bonded")

    def prescribed(self, lam: float, state, taken: set) -> tuple[np.ndarray, np.ndarray]:
        """The active nodes' DOFs the plates prescribe at lam and their displacements (um): the
        `axis` displacement follows the plate; a bonded node's others stay where it was tied."""
        dofs, values = [], []
        for plane in self.planes:
            pos = plane.position(lam)
            for node, tied in self.active_sets[plane.name].items():
                ndofs = 3 * node + np.arange(3)
                nvals = np.empty(3)
                nvals[:] = tied if tied is not None else state.u_um[node]
                nvals[plane.axis] = pos - state.x0_um[node, plane.axis]
                sel = [k for k in range(3) if plane.mode == "bonded" or k == plane.axis]
                sel = [k for k in sel if int(ndofs[k]) not in taken]
                dofs.append(ndofs[sel])
                values.append(nvals[sel])
                taken.update(int(ndofs[k]) for k in sel)
        if not dofs:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        return np.concatenate(dofs), np.concatenate(values)

    def activate(self, lam: float, state) -> bool:
        return self._activate_penetrating(lam, state, self._history)

    def settle(self, lam: float, state, residual: np.ndarray) -> bool:
        """After a converged pass: activate penetrating nodes, release frictionless nodes the
        plate would pull.  True if the active set changed.

        Anti-cycling within one increment (history: (plane, node) -> "activated"/"released",
        and ("releases", plane, node) -> count): a node activated in this increment is released
        at most `contact_releases_per_increment` times in it (default 0: never; an intermediate
        Newton iterate can push a node through the plate that the converged state would pull
        on, which leaves a small adhesive force), and a node released in it is re-activated
        only if it penetrates by more than `contact_reactivation_um`.  The next increment
        starts from a clean slate.
        """
        return self._revise(lam, state, residual, tentative=False)

    def update(self, lam: float, state, residual: np.ndarray) -> bool:
        """At a Newton iterate near convergence: activate penetrating nodes, release frictionless
        nodes the plate would pull (under the anti-cycling rules of `settle`).  True if the
        active set changed.

        A release here is decided on reactions that are not converged, so it is tentative: a
        node released here and then pushed back through the plate (by more than
        `contact_reactivation_um`) before the pass converges is re-activated as if it had never
        been released; the release does not use up the node's releases in the increment
        (`contact_releases_per_increment`) nor make it a node activated in the increment (which
        would keep it on the plate, pulling).  The next `settle` (a converged pass) confirms
        the releases that held and decides on the others under the rules of "passes"; cycling
        between releases here and re-activations is bounded by Newton's cap on the changes
        inside it (`contact_update_max_in_newton` per increment).
        """
        return self._revise(lam, state, residual, tentative=True)

    def active_signature(self) -> tuple:
        return tuple((plane.name, frozenset(self.active_sets[plane.name])) for plane in self.planes)

    # active-set updates ---------------------------------------------------------------------
    def _revise(self, lam: float, state, residual: np.ndarray, tentative: bool) -> bool:
        """Activate penetrating nodes, then release the frictionless plates' pulled nodes
        (`tentative`: `update`'s releases; otherwise `settle`'s, which first make the releases
        made inside Newton final).  True if the active set changed."""
        changed = self._activate_penetrating(lam, state, self._history)
        if not tentative:
            self._tentative = {}  # the releases made inside Newton hold at the converged pass
        for plane in self.planes:
            if plane.mode != "frictionless":
                continue
            changed = self._release_pulled(plane, residual, tentative=tentative) or changed
        return changed

    def _activate_penetrating(self, lam: float, state, history: dict, touching: bool = False) -> bool:
        """Put nodes that penetrate a plate (with `touching`, also those within `contact_tol_um`
        of it) into its active set; True if any was added.

        A node released earlier in this increment is re-activated only if it penetrates by more
        than `contact_reactivation_um` (anti-cycling, see `settle`).
        """
        opt = self.opt
        changed = False
        x = state.x_um
        for plane in self.planes:
            act = self.active_sets[plane.name]
            gap = plane.side * (x[plane.nodes, plane.axis] - plane.position(lam))
            hit = gap <= opt.contact_tol_um if touching else gap < -opt.contact_tol_um
            for node, g in zip(plane.nodes[hit], gap[hit]):
                node = int(node)
                if node in act:
                    continue
                if history.get((plane.name, node)) == "released" and g > -opt.contact_reactivation_um:
                    continue
                act[node] = state.u_um[node].copy() if plane.mode == "bonded" else None
                before = self._tentative.pop((plane.name, node), None) if history is self._history else None
                if before is None:
                    history[(plane.name, node)] = "activated"
                else:  # a tentative release (`update`) undone: the node's history as before it
                    tag, releases = before
                    history.pop((plane.name, node), None)
                    if tag is not None:
                        history[(plane.name, node)] = tag
                    history[("releases", plane.name, node)] = releases
                changed = True
        return changed

    def _release_pulled(self, plane: RigidPlane, residual: np.ndarray, tentative: bool = False) -> bool:
        """Release the active nodes of a frictionless plate that it would pull; True if any.
        `tentative` (from `update`): remember each node's history, to undo on re-activation."""
        opt, history = self.opt, self._history
        act = self.active_sets[plane.name]
        # the reaction r = f_int - f_ext is the force the plate exerts on the body; compression
        # means it points into the body (along +side)
        scale = opt.atol_pN + 1e-9 * np.abs(residual).max()
        changed = False
        for node in list(act):
            releases = history.get(("releases", plane.name, node), 0)
            if history.get((plane.name, node)) == "activated" and releases >= opt.contact_releases_per_increment:
                continue
            if plane.side * residual[3 * node + plane.axis] < -scale:
                if tentative:
                    self._tentative[(plane.name, node)] = (history.get((plane.name, node)), releases)
                del act[node]
                history[(plane.name, node)] = "released"
                history[("releases", plane.name, node)] = releases + 1
                changed = True
        return changed


class ProvisionalSupport:
    """DOFs held where a step starts until bonded plates hold the body: a constraint set (above).

    Between two bonded plates that each have tied one node, the body keeps one rigid mode, the
    spin about the line through those two nodes.  `dofs` hold it (e.g. the tangential
    displacement of a node off that line) at their displacement where the step starts, a
    determinate support: the tied nodes lie on the line, so the moment balance about it leaves
    the support's reaction equal to the moment of the forces the elements do not balance
    (pseudo-viscous stabilisation), zero without them.  Once the bonded plates named in
    `plane_names` tie three nodes that are not collinear (`collinear_tol_um`), the plates hold
    every rigid mode and the support would only over-constrain the body: it is released, for the
    rest of the step, at the iterate that ties them.  `reaction_max_pN` is the largest |reaction|
    of its DOFs at a converged pass while it held them, `held_passes` the number of those passes.
    """

    def __init__(self, dofs, plane_names, active_sets: dict, collinear_tol_um: float = 1e-6):
        self.dofs = np.asarray(dofs, dtype=np.int64).reshape(-1)
        self.plane_names = tuple(plane_names)
        self.active_sets = active_sets
        self.collinear_tol_um = float(collinear_tol_um)
        self.held = True
        self.values_um = None
        self.reaction_max_pN = 0.0
        self.held_passes = 0
        self._backup = True

    def _plates_hold_body(self, state) -> bool:
        nodes = sorted({n for name in self.plane_names for n in self.active_sets.get(name, {})})
        if len(nodes) < 3:
            return False
        x = state.x_um[nodes]
        d = x[1:] - x[0]
        axis = d[np.argmax(np.linalg.norm(d, axis=1))]
        axis = axis / np.linalg.norm(axis)
        off = d - np.outer(d @ axis, axis)
        return bool(np.linalg.norm(off, axis=1).max() > self.collinear_tol_um)

    def _check(self, state) -> bool:
        if self.held and self._plates_hold_body(state):
            self.held = False
            return True
        return False

    # protocol -------------------------------------------------------------------------------
    def start_step(self, state) -> None:
        self.values_um = state.u_um.reshape(-1)[self.dofs].copy()  # translation DOFs come first
        self._check(state)

    def start_increment(self) -> None:
        self._backup = self.held

    def restore(self) -> None:
        self.held = self._backup

    def prescribed(self, lam: float, state, taken: set) -> tuple[np.ndarray, np.ndarray]:
        if not self.held:
            return np.zeros(0, dtype=np.int64), np.zeros(0)
        keep = np.array([int(d) not in taken for d in self.dofs], dtype=bool)
        taken.update(int(d) for d in self.dofs[keep])
        return self.dofs[keep], self.values_um[keep]

    def activate(self, lam: float, state) -> bool:
        return self._check(state)

    def settle(self, lam: float, state, residual: np.ndarray) -> bool:
        if self.held:
            self.reaction_max_pN = max(self.reaction_max_pN, float(np.abs(residual[self.dofs]).max(initial=0.0)))
            self.held_passes += 1
        return self._check(state)

    def update(self, lam: float, state, residual: np.ndarray) -> bool:
        return self._check(state)

    def active_signature(self) -> tuple:
        return (self.held,)


class PenaltyPlanes:
    """Frictionless rigid plates by a penalty or an augmented Lagrangian (`SolverOptions.contact`
    "penalty", "augmented_lagrangian"): a constraint set that prescribes nothing and exerts
    forces instead (see the protocol above).

    A candidate node at gap g = s (x[axis] - position) has penetration p = -g (> 0 through the
    plate).  It is pushed back along the plate normal with f = max(0, lambda + k p), lambda >= 0
    its multiplier (pN; optionally with the kink rounded, `_force_law`).  The penalty k (pN/um)
    is `contact_penalty_factor` times the mean normal diagonal stiffness of the plate's
    candidate nodes in the tangent where the step starts (`calibrate`; felupe's scaling of
    its `ContactRigidPlane`), so it follows the mesh and the materials.  The force is a spring
    but at its kink, where Newton's tangent switches between k and 0 (a semi-smooth Newton
    step), so the contact set changes inside Newton without releases or anti-cycling rules, and
    no node can pull on a plate.

    - "penalty": lambda = 0.  A node pressed with F stands p = F / k inside the plate (reported
      per increment as `contact_penetration_max_um`).
    - "augmented_lagrangian" (Uzawa; Wriggers, Computational Contact Mechanics, 2006, sec.
      6.3.3): after a converged pass every multiplier becomes its node's force, lambda <-
      max(0, lambda + k p), and another pass runs while some multiplier changed by more than
      k `contact_penetration_tol_um`; at the fixed point p = 0 where lambda > 0 and p <= 0
      where lambda = 0, the active set's conditions, to that tolerance.  The multipliers are
      kept from increment to increment of a step (undone with a cut-back), so each increment
      starts with the forces of the last.

    `active_sets` holds, after every converged pass, the nodes the plates push (plane name ->
    {node: None}).
    """

    def __init__(self, planes, active_sets: dict, planes_by_name: dict, options):
        self.planes = list(planes)
        for plane in self.planes:
            if plane.mode != "frictionless":
                raise ValueError(f"RigidPlane {plane.name!r}: a penalty contact is frictionless, not {plane.mode!r}")
            active_sets.setdefault(plane.name, {})
            planes_by_name[plane.name] = plane
        self.active_sets = active_sets
        self.factor = float(options.contact_penalty_factor)
        if not self.factor > 0.0:
            raise ValueError(f"SolverOptions.contact_penalty_factor must be > 0, not {options.contact_penalty_factor!r}")
        self.stiffness_pN_per_um = None  # per plate, from `calibrate`
        self.smoothing_um = float(options.contact_penalty_smoothing_um)
        self.augmented = options.contact == "augmented_lagrangian"
        self.tol_um = float(options.contact_penetration_tol_um)
        self.multipliers_pN = [np.zeros(plane.nodes.size) for plane in self.planes]
        self._backup = [m.copy() for m in self.multipliers_pN]
        self.penetration_max_um = 0.0  # at the last `settle`

    @property
    def calibrated(self) -> bool:
        return self.stiffness_pN_per_um is not None

    def calibrate(self, tangent_diagonal: np.ndarray) -> None:
        """Fix each plate's penalty k = `contact_penalty_factor` x the mean |K_ii| over its
        candidate nodes' normal DOFs i (pN/um), from the body's tangent diagonal."""
        diagonal = np.abs(np.asarray(tangent_diagonal, dtype=float))
        self.stiffness_pN_per_um = []
        for plane in self.planes:
            mean = float(diagonal[3 * plane.nodes + plane.axis].mean()) if plane.nodes.size else 0.0
            if not mean > 0.0:
                raise ValueError(f"RigidPlane {plane.name!r}: its candidate nodes have no normal stiffness "
                                 "to scale the penalty by")
            self.stiffness_pN_per_um.append(self.factor * mean)

    def _effective_depths_um(self, lam: float, state):
        """For each plate: its index, candidate nodes' penetration p = -g plus lambda / k (um;
        the argument of the force law), and p itself."""
        if not self.calibrated:
            raise RuntimeError("PenaltyPlanes: calibrate() with the tangent diagonal before the first force")
        for i, (plane, multipliers) in enumerate(zip(self.planes, self.multipliers_pN)):
            depth = -plane.side * (state.x_um[plane.nodes, plane.axis] - plane.position(lam))
            yield i, plane, depth + multipliers / self.stiffness_pN_per_um[i], depth

    def _force_law(self, i: int, depth_um: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f / side, df/dp) at plate i's effective penetration d = p + lambda / k: k max(d, 0), or with a
        rounding width w > 0 (`contact_penalty_smoothing_um`) the C1 law k (d + w/2)^2 / (2 w)
        for |d| < w/2 (0 below), whose force differs from k max(d, 0) by at most k w / 8 (at
        d = 0)."""
        k, w = self.stiffness_pN_per_um[i], self.smoothing_um
        if w <= 0.0:
            return k * np.maximum(depth_um, 0.0), np.where(depth_um > 0.0, k, 0.0)
        s = np.clip(depth_um + 0.5 * w, 0.0, w)  # 0 .. w across the band
        force = np.where(depth_um >= 0.5 * w, k * depth_um, k * s * s / (2.0 * w))
        stiffness = np.where(depth_um >= 0.5 * w, k, k * s / w)
        return force, stiffness

    # protocol -------------------------------------------------------------------------------
    def start_step(self, state) -> None:
        pass

    def start_increment(self) -> None:
        self._backup = [m.copy() for m in self.multipliers_pN]

    def restore(self) -> None:
        self.multipliers_pN = [m.copy() for m in self._backup]

    def prescribed(self, lam: float, state, taken: set) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(0, dtype=np.int64), np.zeros(0)

    def activate(self, lam: float, state) -> bool:
        return False

    def update(self, lam: float, state, residual: np.ndarray) -> bool:
        return False

    def active_signature(self) -> tuple:
        return ()  # `update` never changes anything

    def settle(self, lam: float, state, residual: np.ndarray) -> bool:
        """After a converged pass: record the pushed nodes as the plates' active sets and the
        deepest penetration; with "augmented_lagrangian" set every multiplier to its node's
        force, and ask for another pass (True) if one changed by more than k
        `contact_penetration_tol_um`."""
        self.penetration_max_um = 0.0
        change_um = 0.0
        for i, plane, effective, depth in self._effective_depths_um(lam, state):
            force = self._force_law(i, effective)[0]
            self.active_sets[plane.name] = {int(node): None for node in plane.nodes[force > 0.0]}
            self.penetration_max_um = max(self.penetration_max_um, float(depth.max(initial=0.0)))
            if self.augmented:
                change_um = max(change_um, float(np.abs(force - self.multipliers_pN[i]).max(initial=0.0))
                                / self.stiffness_pN_per_um[i])
                self.multipliers_pN[i] = force
        return change_um > self.tol_um

    def status(self, lam: float, state) -> np.ndarray:
        """Which candidate nodes the plates push at `state` (bool, in the order of `forces`)."""
        return np.concatenate([self._force_law(i, effective)[0] > 0.0
                               for i, _, effective, _ in self._effective_depths_um(lam, state)])

    def forces(self, lam: float, state, status: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(axis DOFs of the candidate nodes, the plates' forces on them (pN), -df/du (pN/um)).

        With `status` (bool per candidate, as `status` returns): each node on the branch given,
        whatever its penetration, the sharp law's branches extended linearly (k d where True,
        0 where False): the linear model of a Newton step that assumes that contact status."""
        dofs, force, stiffness = [], [], []
        start = 0
        for i, plane, effective, _ in self._effective_depths_um(lam, state):
            f, df = self._force_law(i, effective)
            if status is not None:
                on = status[start:start + plane.nodes.size]
                start += plane.nodes.size
                k = self.stiffness_pN_per_um[i]
                f, df = np.where(on, k * effective, 0.0), np.where(on, k, 0.0)
            dofs.append(3 * plane.nodes + plane.axis)
            force.append(plane.side * f)
            stiffness.append(df)
        return np.concatenate(dofs), np.concatenate(force), np.concatenate(stiffness)

    def touching_dofs(self) -> np.ndarray:
        """The axis DOFs of the nodes in contact at the last `settle`."""
        dofs = [3 * np.array(sorted(self.active_sets[p.name]), dtype=np.int64) + p.axis for p in self.planes]
        return np.concatenate(dofs) if dofs else np.zeros(0, dtype=np.int64)


# forces of a solved history ---------------------------------------------------------------------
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
