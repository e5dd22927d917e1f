"""The Newton driver's load control, Dirichlet handling, contact and failure reporting.

Uses a minimal element set (independent linear springs between DOF pairs, plus an optional
cubic hardening) so that every expected number is a closed form.
"""
import numpy as np
import pytest

from endopipe.fem.contact import RigidPlane, plane_force
from endopipe.fem.elements import LoadParameter
from endopipe.fem.newton import SolverError, solve
from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce, SolverOptions
from endopipe.fem.state import DofMap, State


class Springs:
    """Springs between translational DOF pairs: force k (d + c d^3), d = u_b - u_a."""

    def __init__(self, pairs, k, cubic=0.0, max_stretch_um=np.inf, name="springs"):
        self.name = name
        self.dofs = np.asarray(pairs, dtype=np.int64)
        self.k = float(k)
        self.c = float(cubic)
        self.max_stretch_um = max_stretch_um

    def _d(self, state):
        u = state.u_um.reshape(-1)
        return u[self.dofs[:, 1]] - u[self.dofs[:, 0]]

    def evaluate(self, state, load):
        d = self._d(state)
        f = self.k * (d + self.c * d**3)
        kt = self.k * (1.0 + 3.0 * self.c * d**2)
        fe = np.stack([-f, f], axis=1)
        ke = kt[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])
        return fe, ke

    def energy(self, state, load):
        d = self._d(state)
        return float(np.sum(self.k * (d**2 / 2 + self.c * d**4 / 4)))

    def admissible(self, state):
        return bool(np.all(np.abs(self._d(state)) < self.max_stretch_um))

    def outputs(self, state, load):
        return {"stretch_um": self._d(state)}


def grounded_chain(n_springs, k, cubic=0.0, **kw):
    """Node i at x = i along x; springs i -> i+1 on the x DOFs, y and z DOFs on soft ground springs."""
    n_nodes = n_springs + 1
    pairs = [[3 * i, 3 * (i + 1)] for i in range(n_springs)]
    # ground every y/z DOF to node 0's y/z (held fixed) so the matrix is regular
    for i in range(1, n_nodes):
        pairs += [[1, 3 * i + 1], [2, 3 * i + 2]]
    x0 = np.column_stack([np.arange(n_nodes, dtype=float), np.zeros(n_nodes), np.zeros(n_nodes)])
    dm = DofMap(n_nodes, [])
    return Springs(pairs, k, cubic, **kw), dm, State.initial(x0, 0)


def stiffer_chain_stretch_um(c):
    """(d1, f) of the hardening chain whose second spring is doubled, its end at 2 um: the
    equilibrium k f(d1) = 2 k f(2 - d1), f(d) = d + c d^3, is the real root of a cubic in d1."""
    poly = np.polynomial.Polynomial([0.0, 1.0, 0.0, c])
    roots = (poly - 2.0 * poly(np.polynomial.Polynomial([2.0, -1.0]))).roots()
    return float(roots[np.abs(roots.imag) < 1e-12].real[0]), poly


def test_force_controlled_chain_matches_series_springs():
    springs, dm, st = grounded_chain(4, k=10.0)
    fixed = Dirichlet([0, 1, 2], 0.0)
    step = LoadStep("pull", dirichlet=[fixed], forces=[NodalForce([12], 3.0)], n_increments=2)
    res = solve([springs], dm, st, [step], SolverOptions(linear_solver="superlu"))
    # four springs of k = 10 in series carry 3 pN: the end moves 4 * 3 / 10
    assert res.state.u_um[4, 0] == pytest.approx(1.2, rel=1e-10)
    assert res.reaction([0])[0] == pytest.approx(-3.0, rel=1e-10)
    assert res.complete and len(res.increments) >= 2


@pytest.mark.parametrize("linear_solver", ["superlu", "pardiso", "pardiso-krylov", "pardiso-reuse", "pardiso-unsymmetric"])
def test_hardening_chain_under_prescribed_end(linear_solver):
    k, c = 10.0, 0.5
    springs, dm, st = grounded_chain(2, k=k, cubic=c)
    step = LoadStep("stretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([6], 2.0)], n_increments=4)
    res = solve([springs], dm, st, [step], SolverOptions(linear_solver=linear_solver))
    # symmetric chain: each spring stretches 1 um; force k (1 + c)
    assert res.state.u_um[1, 0] == pytest.approx(1.0, rel=1e-8)
    assert res.reaction([6])[0] == pytest.approx(k * (1 + c), rel=1e-8)
    # Quadratic convergence, from the residual norms of every iteration (residual_history_pN;
    # entry 0 is the previous equilibrium, before the prescribed increment is applied).  By
    # symmetry the first correction already solves this chain exactly (nothing to observe), so
    # the rate is measured on the same chain with the second spring twice as stiff.  One free
    # DOF u (node 1 x) with the end at U: g(u) = k f(u) - 2 k f(U - u), f(d) = d + c d^3; Newton
    # on a scalar equation gives r_{j+1} = |g''| / (2 g'^2) r_j^2 + O(r_j^3) (e.g. Dennis &
    # Schnabel, Numerical Methods for Unconstrained Optimization, 2.4).  The linear systems
    # differ between iterations in one entry, so the inexact solvers ("pardiso-krylov",
    # "pardiso-reuse") solve them to round-off here and keep the rate too.
    stiffer = Springs([[3, 6]], k, c, name="stiffer")  # in parallel with spring 1 -> 2: 2 k
    springs, dm, st = grounded_chain(2, k=k, cubic=c)
    res = solve([springs, stiffer], dm, st, [step], SolverOptions(linear_solver=linear_solver))
    d1, poly = stiffer_chain_stretch_um(c)
    assert res.state.u_um[1, 0] == pytest.approx(d1, rel=1e-8)
    assert res.reaction([6])[0] == pytest.approx(k * poly(d1), rel=1e-8)
    floor = 1e-12 * k * poly(d1)  # round-off of the residual
    orders = []
    for rec in res.increments:
        r = np.asarray(rec["residual_history_pN"][1:])
        r = r[: np.flatnonzero(r <= floor)[0]] if np.any(r <= floor) else r  # iterates above round-off
        # order estimate log(r_{j+1} / r_j) / log(r_j / r_{j-1}) of three consecutive iterates
        orders += [np.log(r[j + 1] / r[j]) / np.log(r[j] / r[j - 1]) for j in range(1, len(r) - 1)]
    assert len(orders) >= 2 and min(orders) >= 1.8
    # and the last increment's asymptotic constant is the closed form at the solution (rel 1e-2:
    # the iterate before the last is ~1e-5 um off the solution, so g', g'' differ by ~1e-5 there)
    d2 = 2.0 - d1
    g1 = k * (1 + 3 * c * d1**2) + 2 * k * (1 + 3 * c * d2**2)
    g2 = k * 6 * c * d1 - 2 * k * 6 * c * d2
    r = np.asarray(res.increments[-1]["residual_history_pN"][1:])
    assert r[-1] > floor and r[-1] / r[-2] ** 2 == pytest.approx(abs(g2) / (2 * g1**2), rel=1e-2)


def test_steps_ramp_from_previous_state_and_forces_ramp_to_zero():
    springs, dm, st = grounded_chain(1, k=5.0)
    steps = [
        LoadStep("push", dirichlet=[Dirichlet([0, 1, 2], 0.0)], forces=[NodalForce([3], 5.0)], n_increments=2),
        LoadStep("release", dirichlet=[Dirichlet([0, 1, 2], 0.0)], forces=[], n_increments=2),
    ]
    seen = []
    res = solve([springs], dm, st, steps, SolverOptions(linear_solver="superlu"),
                on_increment=lambda rec, state, r: seen.append((rec["time"], state.u_um[1, 0])))
    times, u = np.array(seen).T
    assert np.all(np.diff(times) > 0)
    assert u[np.argmin(np.abs(times - 1.0))] == pytest.approx(1.0)
    assert res.state.u_um[1, 0] == pytest.approx(0.0, abs=1e-12)


def test_frictionless_plate_contact_and_release():
    # node 1 hangs on a spring (k) above node 0 (fixed) at z = 1; a plate comes down from z = 2
    # to z = 0.5 (body below the plate: side -1), then goes back up to z = 3
    k = 4.0
    x0 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    dm = DofMap(2, [])
    springs = Springs([[2, 5], [0, 3], [1, 4]], k)
    fix = Dirichlet([0, 1, 2], 0.0)
    down = RigidPlane("plate", [1], axis=2, side=-1, start_um=2.0, end_um=0.5)
    up = RigidPlane("plate", [1], axis=2, side=-1, start_um=0.5, end_um=3.0)
    steps = [LoadStep("down", dirichlet=[fix], contacts=[down], n_increments=6),
             LoadStep("up", dirichlet=[fix], contacts=[up], n_increments=5)]
    forces = []
    res = solve([springs], dm, State.initial(x0, 0), steps, SolverOptions(linear_solver="superlu"),
                on_increment=lambda rec, state, r: forces.append((rec["time"], state.x_um[1, 2], plane_force(r, down)[2])))
    forces = np.array(forces)
    at_bottom = forces[np.argmin(np.abs(forces[:, 0] - 1.0))]
    assert at_bottom[1] == pytest.approx(0.5, abs=1e-9)
    # the plate pushes down on the body with k * 0.5
    assert at_bottom[2] == pytest.approx(-k * 0.5, rel=1e-8)
    # before touching (plate above z = 1) there is no force and no penetration
    early = forces[forces[:, 0] < 1.0 / 3.0 - 1e-9]
    assert np.all(early[:, 2] == 0.0)
    # after going back up the node is released and the spring is unloaded
    assert res.state.x_um[1, 2] == pytest.approx(1.0, abs=1e-9)
    assert res.contact_active["plate"] == {}


def test_bonded_plate_pulls_back():
    k = 2.0
    x0 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    dm = DofMap(2, [])
    springs = Springs([[2, 5], [0, 3], [1, 4]], k)
    fix = Dirichlet([0, 1, 2], 0.0)
    steps = [LoadStep("press", dirichlet=[fix], contacts=[RigidPlane("pip", [1], 2, -1, 1.2, 0.8, "bonded")], n_increments=4),
             LoadStep("pull", dirichlet=[fix], contacts=[RigidPlane("pip", [1], 2, -1, 0.8, 1.5, "bonded")], n_increments=4)]
    res = solve([springs], dm, State.initial(x0, 0), steps, SolverOptions(linear_solver="superlu"))
    assert res.state.x_um[1, 2] == pytest.approx(1.5)
    assert res.reaction([5])[0] == pytest.approx(k * 0.5)  # the plate pulls up on the body


def test_failure_names_step_and_keeps_last_converged_state():
    springs, dm, st = grounded_chain(1, k=1.0, max_stretch_um=0.55)
    step = LoadStep("overstretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([3], 1.0)], n_increments=10)
    with pytest.raises(SolverError) as err:
        solve([springs], dm, st, [step], SolverOptions(linear_solver="superlu"))
    e = err.value
    assert e.step == "overstretch"
    assert "overstretch" in str(e) and "load fraction" in str(e)
    assert 0.5 <= e.load_fraction < 0.55
    assert not e.result.complete
    assert e.result.state.u_um[1, 0] == pytest.approx(e.load_fraction)


def test_bad_load_history_is_rejected_before_work():
    springs, dm, st = grounded_chain(1, k=1.0)
    with pytest.raises(ValueError, match="prescribed twice"):
        solve([springs], dm, st, [LoadStep("x", dirichlet=[Dirichlet([0], 0.0), Dirichlet([0], 1.0)])])
    with pytest.raises(ValueError, match="out of range"):
        solve([springs], dm, st, [LoadStep("x", dirichlet=[Dirichlet([99], 0.0)])])
    with pytest.raises(ValueError, match="axis"):
        RigidPlane("p", [0], axis=3, side=1, start_um=0, end_um=1)


class GainSprings(Springs):
    """Springs that declare a load parameter "gain" and record every `load` they are given."""

    load_parameters = {"gain": LoadParameter(initial=0.25, step_default=2.0)}

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.loads = []

    def evaluate(self, state, load):
        self.loads.append(dict(load))
        return super().evaluate(state, load)


def test_load_parameters_ramp_by_name_to_every_element_set():
    """A step sets a parameter by name; it ramps from the set's initial value (before the first
    step) or from where the previous step left it, and a step that does not name it ramps it
    to the set's step default.  Every set gets the same `load`, also one that declares nothing."""
    x0 = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    dm = DofMap(2, [])
    gain, plain = GainSprings([[0, 3]], 1.0, name="gain"), GainSprings([[1, 4], [2, 5]], 1.0, name="plain")
    plain.load_parameters = {}
    steps = [LoadStep("a", dirichlet=[Dirichlet([0, 1, 2, 4, 5], 0.0)], parameters={"gain": 1.0}, n_increments=2),
             LoadStep("b", dirichlet=[Dirichlet([0, 1, 2, 4, 5], 0.0)], n_increments=2)]
    seen = []
    res = solve([gain, plain], dm, State.initial(x0, 0), steps, SolverOptions(linear_solver="superlu"),
                on_increment=lambda rec, st, r: seen.append((rec["step"], rec["load_fraction"], dict(r.load))))
    expected = {"a": lambda lam: 0.25 + lam * (1.0 - 0.25), "b": lambda lam: 1.0 + lam * (2.0 - 1.0)}
    assert [name for name, _, _ in seen] == ["a", "a", "b", "b"]
    for name, lam, load in seen:
        assert load == {"gain": expected[name](lam)}
    assert res.load == {"gain": 2.0}
    assert gain.loads == plain.loads and {"gain": 0.625} in gain.loads
    # resumed from a history whose sets took no "gain": it starts at the step default
    first = solve([plain], dm, State.initial(x0, 0), steps[1:], SolverOptions(linear_solver="superlu"))
    assert first.load == {}
    gain.loads.clear()
    last = LoadStep("c", dirichlet=[Dirichlet([0, 1, 2, 4, 5], 0.0)], parameters={"gain": 3.0}, n_increments=2)
    solve([gain], dm, State.initial(x0, 0), [last], SolverOptions(linear_solver="superlu"), resume=first)
    assert gain.loads[0] == {"gain": 2.5} and gain.loads[-1] == {"gain": 3.0}  # lam = 0.5, then 1


def test_a_load_parameter_no_element_set_takes_is_rejected_before_work():
    springs, dm, st = grounded_chain(1, k=1.0)
    seen = []
    steps = [LoadStep("ok", dirichlet=[Dirichlet([0, 1, 2], 0.0)], n_increments=1),
             LoadStep("typo", dirichlet=[Dirichlet([0, 1, 2], 0.0)], parameters={"prestrain_scal": 1.0})]
    with pytest.raises(ValueError, match=r"step 'typo': no element set takes the load parameter 'prestrain_scal'; "
                                         r"the element sets take: none"):
        solve([springs], dm, st, steps, on_increment=lambda *a: seen.append(a))
    assert seen == []
    gain = GainSprings([[0, 3]], 1.0)
    with pytest.raises(ValueError, match=r"the element sets take: 'gain'"):
        solve([springs, gain], dm, st, steps)
    other = GainSprings([[0, 3]], 1.0, name="other")
    other.load_parameters = {"gain": LoadParameter(initial=0.0, step_default=2.0)}
    with pytest.raises(ValueError, match="declares the load parameter 'gain'"):
        solve([gain, other], dm, st, steps[:1])


def test_stabilization_pins_neutral_modes_and_lags_by_c_du():
    """Node 1 hangs on a spring in x only: its y and z are neutral (zero stiffness), so the
    tangent is singular without the stabilisation.  On y, z it costs nothing (no force drives
    them); on x it adds c (u - u_increment_start): then k u + c (u - u_prev) = F per increment."""
    x0 = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    dm = DofMap(2, [])
    k, c, force = 2.0, 0.5, 1.0
    springs = Springs([[0, 3]], k)
    step = LoadStep("pull", dirichlet=[Dirichlet([0, 1, 2], 0.0)], forces=[NodalForce([3], force)], n_increments=2)
    res = solve([springs], dm, State.initial(x0, 0), [step], SolverOptions(linear_solver="superlu"),
                stabilization=([4, 5], c))
    assert res.state.u_um[1, 0] == pytest.approx(force / k, rel=1e-9)
    assert np.abs(res.state.u_um[1, 1:]).max() == 0.0
    assert all(rec["stabilization_force_max_pN"] == 0.0 for rec in res.increments)
    seen = []
    solve([springs], dm, State.initial(x0, 0), [step], SolverOptions(linear_solver="superlu"),
          stabilization=([3, 4, 5], c),
          on_increment=lambda rec, st, r: seen.append((rec["load_fraction"], st.u_um[1, 0], rec["stabilization_force_max_pN"])))
    u_prev = 0.0
    for lam, u, f_stab in seen:
        assert k * u + c * (u - u_prev) == pytest.approx(lam * force, rel=1e-9)
        assert f_stab == pytest.approx(c * (u - u_prev), rel=1e-9)
        u_prev = u
    assert u_prev < force / k  # the lag: the stabilised answer trails the static one


def test_stabilization_element_set_is_a_spring_to_the_increment_start():
    """The stabilisation as an element set: fe = c (u - u_start) on each listed DOF with c > 0,
    ke = c, energy c (u - u_start)^2 / 2 (its gradient is fe); bad DOF lists are refused."""
    from endopipe.fem.elements.stabilization import PseudoViscousStabilization

    stab = PseudoViscousStabilization([4, 0, 5], [2.0, 0.0, 0.5], n_nodes=2)
    np.testing.assert_array_equal(stab.dofs, [[4], [5]])
    st = State.initial(np.zeros((2, 3)), 0)
    st.u_um[1] = [0.3, 0.1, -0.2]
    stab.start_increment(st)
    st.u_um[1] = [0.7, 0.4, 0.6]
    fe, ke = stab.evaluate(st, {})
    np.testing.assert_allclose(fe[:, 0], [2.0 * 0.3, 0.5 * 0.8], rtol=1e-12)
    np.testing.assert_array_equal(ke[:, 0, 0], [2.0, 0.5])
    assert stab.energy(st) == pytest.approx(0.5 * 2.0 * 0.3**2 + 0.5 * 0.5 * 0.8**2, rel=1e-12)
    assert stab.in_force_reference is False
    with pytest.raises(ValueError, match="listed twice"):
        PseudoViscousStabilization([4, 4], 1.0, n_nodes=2)
    with pytest.raises(ValueError, match="translational DOFs only"):
        PseudoViscousStabilization([6], 1.0, n_nodes=2)


def test_dirichlet_from_step_start_adds_to_where_the_step_starts():
    """Step 1 pulls the free end to 1.0 um; step 2 prescribes 0.5 um: as a total the end goes back
    to 0.5 um, `from_step_start=True` moves it on to 1.5 um (one spring of k = 4: reaction k u).
    A DOF free in step 1 and held with 0 from the step start stays where step 1 left it."""
    springs, dm, st = grounded_chain(2, k=4.0)
    fixed = Dirichlet([0, 1, 2], 0.0)
    pull = LoadStep("pull", dirichlet=[fixed, Dirichlet([6], 1.0)], n_increments=2)
    for relative, end in ((False, 0.5), (True, 1.5)):
        step2 = LoadStep("more", dirichlet=[fixed, Dirichlet([6], 0.5, from_step_start=relative),
                                            Dirichlet([3], 0.0, from_step_start=True)], n_increments=2)
        res = solve([springs], dm, st, [pull, step2], SolverOptions(linear_solver="superlu"))
        assert res.state.u_um[2, 0] == pytest.approx(end, rel=1e-12)
        assert res.state.u_um[1, 0] == pytest.approx(0.5, rel=1e-12)  # held at step 1's midpoint
        assert res.reaction([6])[0] == pytest.approx(4.0 * (end - 0.5), rel=1e-10)


def test_secant_predictor_is_exact_on_a_linear_path():
    """State.extrapolated: u + ratio (u - u_prev) and R <- expm(ratio theta) R, theta the spatial
    rotation of R R_prev^T; on u linear in lam and rotations by lam w about fixed axes applied
    to non-trivial initial rotations, it lands on the path's state exactly (the other product
    order, R_prev^T R, would turn the axes by R0 and miss)."""
    from endopipe.fem.state import rotation_matrix

    x0 = np.arange(9.0).reshape(3, 3)
    a = np.array([[0.3, -0.1, 0.2], [0.0, 0.5, -0.4], [1.0, 0.2, 0.1]])
    w = np.array([[0.4, -0.2, 0.3], [0.0, 0.0, 0.7]])
    r0 = rotation_matrix(np.array([[0.5, 0.1, -0.3], [-0.2, 0.9, 0.4]]))

    def on_path(lam):
        return State(x0, lam * a, rotation_matrix(lam * w) @ r0)

    predicted = on_path(0.5).extrapolated(on_path(0.2), (0.9 - 0.5) / (0.5 - 0.2))
    assert np.allclose(predicted.u_um, on_path(0.9).u_um, atol=1e-14)
    assert np.allclose(predicted.rot, on_path(0.9).rot, atol=1e-12)


def test_secant_predictor_saves_iterations_and_lands_on_the_same_equilibria():
    """The predictor changes only Newton's first iterate: on the hardening chain (asymmetric,
    so no correction is exact) under a prescribed end in 8 equal increments, every increment
    but the first starts from the extrapolation, the iterations drop, and every converged state
    equals the one without a predictor to the solver tolerance."""
    k, c = 10.0, 0.5
    results = {}
    for predictor in ("none", "secant"):
        springs, dm, st = grounded_chain(2, k=k, cubic=c)
        stiffer = Springs([[3, 6]], k, c, name="stiffer")
        step = LoadStep("stretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([6], 2.0)], n_increments=8,
                        max_increment=1.0 / 8)
        opt = SolverOptions(linear_solver="superlu", predictor=predictor, keep_states=True)
        results[predictor] = solve([springs, stiffer], dm, st, [step], opt)
    plain, secant = results["none"], results["secant"]
    assert [rec["predicted"] for rec in secant.increments] == [False] + [True] * 7
    assert not any(rec["predicted"] for rec in plain.increments)
    assert [r["load_fraction"] for r in secant.increments] == pytest.approx([r["load_fraction"] for r in plain.increments])
    for a, b in zip(plain.states, secant.states):
        assert np.allclose(a.u_um, b.u_um, rtol=0, atol=1e-8)
    its = {name: sum(rec["iterations"] for rec in res.increments) for name, res in results.items()}
    assert its["secant"] < its["none"], its


def _increment_sizes(**options):
    """The load fractions of the hardening chain (asymmetric, 3-4 Newton iterations an
    increment) stretched to its end in a step of nominally 8 increments, and its result."""
    springs, dm, st = grounded_chain(2, k=10.0, cubic=0.5)
    stiffer = Springs([[3, 6]], 10.0, 0.5, name="stiffer")
    step = LoadStep("stretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([6], 2.0)], n_increments=8)
    res = solve([springs, stiffer], dm, st, [step], SolverOptions(linear_solver="superlu", **options))
    return [r["load_fraction"] for r in res.increments], res


def test_easy_increments_grow_up_to_max_increment_factor_over_n():
    """Every increment easy (easy_iterations 100): each grows by `growth` until it reaches
    max_increment_factor / n_increments, then stays there; the equilibrium is the closed form's."""
    d1 = stiffer_chain_stretch_um(0.5)[0]
    lams, res = _increment_sizes(easy_iterations=100, growth=2.0, max_increment_factor=4.0)
    assert lams == pytest.approx([0.125, 0.375, 0.875, 1.0])  # 1/8, 2/8, 4/8 (the cap), the rest
    assert res.state.u_um[1, 0] == pytest.approx(d1, rel=1e-8)
    lams, _ = _increment_sizes(easy_iterations=100, growth=2.0)  # the default cap, 2 / n
    assert lams == pytest.approx([0.125, 0.375, 0.625, 0.875, 1.0])
    lams, _ = _increment_sizes(easy_iterations=1, growth=2.0, max_increment_factor=4.0)  # none easy: fixed
    assert lams == pytest.approx(np.arange(1, 9) / 8)


def test_hard_increments_shrink_the_next_before_a_cut_back():
    """Every increment hard (easy_iterations 1, hard_iterations 2): each is 1 / growth of the
    one before, with no cut-back, and the equilibrium is the same."""
    d1 = stiffer_chain_stretch_um(0.5)[0]
    lams, res = _increment_sizes(easy_iterations=1, hard_iterations=2, growth=2.0, max_iterations=25)
    sizes = np.diff([0.0] + lams)
    assert sizes[:4] == pytest.approx([0.125, 0.0625, 0.03125, 0.015625])
    assert all(r["cutbacks_before"] == 0 for r in res.increments)
    assert res.state.u_um[1, 0] == pytest.approx(d1, rel=1e-8)


def _plate_over_four_nodes(mode, grow_after_bonding):
    """Four nodes on ground springs at heights 1.0, 0.9, 0.8 and 0.7 um under a plate (`mode`)
    coming down from 1.05 to 0.5 um in nominally 11 increments, every increment easy (linear
    springs, easy_iterations 100): (increment sizes, their records, the result)."""
    x0 = np.array([[0.0, 0.0, 0.0]] + [[float(i), 0.0, 1.1 - 0.1 * i] for i in range(1, 5)])
    springs = Springs([[d, 3 * i + d] for i in range(1, 5) for d in range(3)], 4.0)
    plate = RigidPlane("plate", [1, 2, 3, 4], axis=2, side=-1, start_um=1.05, end_um=0.5, mode=mode)
    step = LoadStep("down", dirichlet=[Dirichlet([0, 1, 2], 0.0)], contacts=[plate], n_increments=11)
    opt = SolverOptions(linear_solver="superlu", easy_iterations=100, growth=2.0, max_increment_factor=8.0,
                        grow_after_bonding=grow_after_bonding)
    res = solve([springs], DofMap(5, []), State.initial(x0, 0), [step], opt)
    return np.diff([0.0] + [r["load_fraction"] for r in res.increments]), res.increments, res


@pytest.mark.parametrize("mode", ["bonded", "frictionless"])
def test_an_increment_in_which_nodes_bonded_does_not_grow_the_next_unless_allowed(mode):
    """grow_after_bonding False: an increment in which a node was tied to a bonded plate keeps
    the next increment's size, one without grows it; a frictionless plate's contacts do not
    count. True (the default): every easy increment grows the next. Every node ends on the
    plate at 0.5 um either way."""
    for allowed in (True, False):
        sizes, records, res = _plate_over_four_nodes(mode, allowed)
        assert res.state.x_um[1:, 2] == pytest.approx(0.5, abs=1e-12)
        assert sum(r["bonded_joins"] for r in records) == (4 if mode == "bonded" else 0)
        joined = [k for k, r in enumerate(records[:-1]) if r["active_contacts"]["plate"] > (
            records[k - 1]["active_contacts"]["plate"] if k else 0)]
        assert joined, "no increment saw a node join the plate"
        if allowed or mode == "frictionless":
            assert any(sizes[k + 1] > sizes[k] for k in joined)
        else:
            assert all(sizes[k + 1] == pytest.approx(sizes[k]) for k in joined if k + 1 < len(sizes) - 1)
            quiet = [k for k, r in enumerate(records[:-2]) if r["bonded_joins"] == 0]
            assert any(sizes[k + 1] > sizes[k] for k in quiet)


@pytest.mark.parametrize("options, match", [({"hard_iterations": 4}, "hard_iterations \\(4\\) must be 0"),
                                            ({"growth": 0.5}, "growth and max_increment_factor must be >= 1"),
                                            ({"max_increment_factor": 0.5}, "must be >= 1, not 1.5 and 0.5")])
def test_an_increment_control_that_contradicts_itself_is_refused(options, match):
    with pytest.raises(ValueError, match=match):
        SolverOptions(**options)


def test_an_unknown_predictor_is_refused():
    with pytest.raises(ValueError, match="predictor must be one of none, secant"):
        SolverOptions(predictor="linear")


class _InexactSolver:
    """SuperLU, then an error added that leaves exactly ||b - K x|| = rtol ||b|| (as an
    inexact linear solver may); records the rtol Newton asked for at every solve."""

    name = "inexact"

    def __init__(self):
        from endopipe.fem.linsolve import SuperLUSolver

        self.exact = SuperLUSolver()
        self.asked = []
        self.solves = self.factorisations = 0

    def solve(self, pattern, data, rhs, rtol=None):
        self.asked.append(rtol)
        self.solves += 1
        x = self.exact.solve(pattern, data, rhs)
        if rtol is None:
            return x
        direction = np.ones_like(rhs) / np.sqrt(rhs.size)  # the error e: K e = rtol ||b|| direction
        return x + self.exact.solve(pattern, data, rtol * np.linalg.norm(rhs) * direction)


@pytest.mark.parametrize("forcing", [0.0, 1e-3, 0.05])
def test_inexact_newton_directions_reach_the_same_equilibria(monkeypatch, forcing):
    """linear_forcing eta: every Newton direction is solved only to
    min(max(eta ||b||, tol / 10), ||b|| / 10) (0: to the solver's full accuracy, rtol None).
    With a solver that errs by exactly that much, the hardening chain still converges to its
    closed-form equilibrium, to the Newton tolerance, in every increment."""
    from endopipe.fem import newton

    solver = _InexactSolver()
    monkeypatch.setattr(newton, "make_linear_solver", lambda name: solver)
    k, c = 10.0, 0.5
    springs, dm, st = grounded_chain(2, k=k, cubic=c)
    stiffer = Springs([[3, 6]], k, c, name="stiffer")
    step = LoadStep("stretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([6], 2.0)], n_increments=4)
    res = solve([springs, stiffer], dm, st, [step], SolverOptions(linear_forcing=forcing))
    d1, poly = stiffer_chain_stretch_um(c)
    assert res.state.u_um[1, 0] == pytest.approx(d1, rel=1e-6)
    assert res.reaction([6])[0] == pytest.approx(k * poly(d1), rel=1e-6)
    if forcing == 0.0:
        assert solver.asked == [None] * solver.solves
    else:
        assert all(forcing <= rtol <= 0.1 for rtol in solver.asked), solver.asked
        assert max(solver.asked) > forcing  # near convergence only tol / 10 is asked for


@pytest.mark.parametrize("forcing", [-1e-3, 1.0])
def test_a_linear_forcing_outside_0_1_is_refused(forcing):
    with pytest.raises(ValueError, match="linear_forcing must be >= 0 and < 1"):
        SolverOptions(linear_forcing=forcing)


def _stiffened_chain_run(**options):
    k, c = 10.0, 0.5
    springs, dm, st = grounded_chain(2, k=k, cubic=c)
    stiffer = Springs([[3, 6]], k, c, name="stiffer")
    step = LoadStep("stretch", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([6], 2.0)], n_increments=4,
                    max_increment=0.25)
    res = solve([springs, stiffer], dm, st, [step], SolverOptions(linear_solver="pardiso-single", growth=1.0, **options))
    return res, stiffer_chain_stretch_um(c)[0]


def test_correction_estimate_saves_the_last_iteration_and_keeps_the_equilibrium():
    """correction_estimate: an iterate that meets the residual tolerance is converged when the
    next correction, estimated with the last factorisation, meets utol, instead of after one
    more factorised iteration; the equilibrium is the closed form's to the same tolerance."""
    plain, d1 = _stiffened_chain_run()
    estimated, _ = _stiffened_chain_run(correction_estimate=True)
    for res in (plain, estimated):
        assert res.state.u_um[1, 0] == pytest.approx(d1, rel=1e-8)
    its = [sum(r["iterations"] for r in res.increments) for res in (plain, estimated)]
    assert its[1] < its[0], its


def test_correction_estimate_refuses_a_large_next_correction():
    """With a loose residual test (rtol 1e-2) and a strict increment test (utol 1e-10), the
    estimate keeps Newton going while the next correction is large: the state is the plain
    test's (1.3e-6 off the closed form, where the residual falls below 1e-3 tol), not the
    4e-3 an iterate accepted on its residual alone would leave."""
    plain, d1 = _stiffened_chain_run(rtol=1e-2, utol=1e-10, etol=0.0)
    estimated, _ = _stiffened_chain_run(rtol=1e-2, utol=1e-10, etol=0.0, correction_estimate=True)
    assert estimated.state.u_um[1, 0] == pytest.approx(plain.state.u_um[1, 0], rel=1e-12)
    assert estimated.state.u_um[1, 0] == pytest.approx(d1, rel=1e-5)


def test_a_restart_from_any_checkpoint_gives_the_same_history_bit_for_bit():
    """Two steps on a hardening chain, the first with increments that are cut back (Newton misses
    its 5 iterations on the whole step) and then grow: restarted from
    each checkpoint, the history makes the same increments and ends in the same state, exactly."""
    import pickle

    def run(**kw):
        springs, dm, st = grounded_chain(3, k=10.0, cubic=50.0)
        stiffer = Springs([[3, 6]], 10.0, 50.0, name="stiffer")  # breaks the chain's symmetry
        steps = [LoadStep("pull", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([9], 3.0)], n_increments=1),
                 LoadStep("push", dirichlet=[Dirichlet([0, 1, 2], 0.0), Dirichlet([9], 1.0)], n_increments=3)]
        return solve([springs, stiffer], dm, st, steps, SolverOptions(linear_solver="superlu", max_iterations=5), **kw)

    checkpoints = []
    whole = run(on_checkpoint=lambda c: checkpoints.append(pickle.dumps(c)))
    assert len(checkpoints) == len(whole.increments) >= 5
    assert max(r["cutbacks"] for r in whole.increments) >= 1  # the history did cut back
    for k, blob in enumerate(checkpoints[:-1]):
        again = run(restart=pickle.loads(blob))
        assert np.array_equal(again.state.u_um, whole.state.u_um)
        assert np.array_equal(again.residual, whole.residual)
        assert [(r["step"], r["load_fraction"], r["iterations"]) for r in again.increments] == \
            [(r["step"], r["load_fraction"], r["iterations"]) for r in whole.increments], f"from checkpoint {k}"


def test_a_checkpoint_of_a_step_with_plates_is_not_resumable():
    springs, dm, st = grounded_chain(1, k=10.0)
    plate = RigidPlane("plate", [1], axis=0, side=-1, start_um=2.0, end_um=0.5)
    step = LoadStep("press", dirichlet=[Dirichlet([0, 1, 2], 0.0)], contacts=[plate], n_increments=2)
    seen = []
    solve([springs], dm, st, [step], SolverOptions(linear_solver="superlu"), on_checkpoint=seen.append)
    assert seen and not seen[-1].resumable
    with pytest.raises(ValueError, match="plates or provisional supports"):
        solve([springs], dm, st, [step], SolverOptions(linear_solver="superlu"), restart=seen[0])
