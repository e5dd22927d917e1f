"""Solver paths with closed forms: resuming a load history, tension-only bracing that goes
slack inside a Newton increment, and the post-buckled elastica of a beam column.

Units: um, pN.  Each expected value is written out next to its check with its source.
"""
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from endopipe.fem.elements.beam import BeamElementSet, tube_section
from endopipe.fem.elements.truss import TrussElementSet
from endopipe.fem.contact import RigidPlane
from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce, SolverOptions
from endopipe.fem.state import DofMap, State

E_MT, D_OUT, D_IN = 1.2e9, 25e-3, 17e-3  # microtubule: E (Pa), tube diameters (um)


def _close(actual, expected, rtol=1e-10):
    """Equal to rtol relative to the largest entry (zeros included)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = max(np.abs(expected).max(initial=0.0), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


# ---------------------------------------------------------------------------------------------
def _cable_net_with_strut():
    """Two free nodes (0, 1) on prestressed tension-only cables to six fixed supports (2..7),
    cable 0-1 between them, and a two-element beam strut (nodes 8 - 9 - 0) clamped at node 8,
    so that node 0 and node 9 carry rotations."""
    x0 = np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, -0.2],
                   [-1.5, 0.0, 0.0], [-0.5, 1.0, 0.0], [-0.5, -1.0, 0.0],
                   [1.5, 0.0, -0.2], [0.5, 1.0, -0.2], [0.5, -1.0, -0.2],
                   [-0.5, 0.0, 1.0], [-0.5, 0.0, 0.5]])
    dm = DofMap(len(x0), [0, 8, 9])
    tconn = np.array([[0, 2], [0, 3], [0, 4], [0, 1], [1, 5], [1, 6], [1, 7]])
    cables = TrussElementSet("cables", tconn, x0, dm.solid_element_dofs(tconn), 100.0, -0.05,
                             slack_smoothing_strain=1e-4)
    bconn = np.array([[8, 9], [9, 0]])
    strut = BeamElementSet("strut", bconn, x0, dm.beam_element_dofs(bconn), dm.rot_index_of_node[bconn],
                           20.0, 8.0, 1.0, 0.05, 0.1)
    return x0, dm, [cables, strut]


def test_resume_continues_exactly_as_one_history():
    """Steps [A, B] in one `solve` must give what `solve([A])` and then `solve([B], resume=...)`
    give: resuming carries the state (displacements and nodal rotations), the external forces
    (ramped from, not from zero), the prestrain scale (ramped from 1, not from 0) and the
    contact active set.  The model exercises each: step A ramps the cable prestress in
    (eps0 = -0.05, scale 0 -> 1) while a frictionless plate comes down onto both free nodes
    and a nodal force acts; step B lowers the prestress (scale 1 -> 0.6), lifts the plate so
    that one node is released, changes the forces and moves a support (a Dirichlet value
    ramping from the current one).  Every increment of B (state, load fraction, iterations,
    residual history, contact count) and the final u, rotations, residual vector, f_ext,
    load and active sets must agree to 1e-10 (the arithmetic is the same, so in practice
    bit for bit)."""
    x0, dm, sets = _cable_net_with_strut()
    supports = (dm.translation_dofs([2, 3, 4, 5, 6, 7, 8]).ravel().tolist() + dm.rotation_dofs([8]).ravel().tolist())
    moved = int(dm.translation_dofs(5)[0])
    held = [d for d in supports if d != moved]
    a = LoadStep("press", dirichlet=[Dirichlet(supports, 0.0)], forces=[NodalForce([4], 1.0)],
                 contacts=[RigidPlane("plate", [0, 1], 2, -1, 0.3, -0.35)], parameters={"prestrain_scale": 1.0},
                 n_increments=4)
    b = LoadStep("relax", dirichlet=[Dirichlet(held, 0.0), Dirichlet([moved], 0.1)],
                 forces=[NodalForce([1, 3], [2.0, -1.5])],
                 contacts=[RigidPlane("plate", [0, 1], 2, -1, -0.35, -0.1)], parameters={"prestrain_scale": 0.6},
                 n_increments=4)
    opt = SolverOptions(linear_solver="superlu")

    def recorder(into):
        return lambda rec, state, result: into.append((dict(rec), state.copy()))

    seen_once, seen_split = [], []
    once = solve(sets, dm, State.initial(x0, dm.n_rot), [a, b], opt, on_increment=recorder(seen_once))
    first = solve(sets, dm, State.initial(x0, dm.n_rot), [a], opt)
    f_ext_a = first.f_ext.copy()
    active_a = {k: dict(v) for k, v in first.contact_active.items()}
    split = solve(sets, dm, State.initial(x0, dm.n_rot), [b], opt, resume=first, on_increment=recorder(seen_split))
    assert once.complete and first.complete and split.complete

    # the pieces of state carried across the resume are all non-trivial here
    assert first.load["prestrain_scale"] == pytest.approx(1.0) and once.load["prestrain_scale"] == pytest.approx(0.6)
    assert f_ext_a[4] == pytest.approx(1.0)
    assert active_a == {"plate": {0: None, 1: None}}
    assert once.contact_active == {"plate": {0: None}}  # node 1 released in step B
    assert once.state.u_um[5, 0] == pytest.approx(0.1)
    assert np.abs(first.state.rot[0] - np.eye(3)).max() > 1e-3  # node 0 rotates
    assert np.abs(once.state.rot[0] - first.state.rot[0]).max() > 1e-3

    # one history == two solves, increment by increment through step B ...
    tail = [(rec, st) for rec, st in seen_once if rec["step"] == "relax"]
    assert len(tail) == len(seen_split) >= 2
    for (r1, s1), (r2, s2) in zip(tail, seen_split):
        for key in ("step", "step_index", "time", "load_fraction", "iterations", "active_set_passes",
                    "active_contacts", "cutbacks"):
            assert r1[key] == r2[key], key
        _close(r2["residual_history_pN"], r1["residual_history_pN"])
        _close(s2.u_um, s1.u_um)
        _close(s2.rot, s1.rot)
    # ... and in the final result
    _close(split.state.u_um, once.state.u_um)
    _close(split.state.rot, once.state.rot)
    _close(split.residual, once.residual)
    _close(split.f_ext, once.f_ext)
    assert split.load == pytest.approx(once.load, rel=1e-12)
    assert split.contact_active == once.contact_active
    # resuming does not change the result it started from
    _close(first.f_ext, f_ext_a)
    assert first.contact_active == active_a


# ---------------------------------------------------------------------------------------------
def _braced_square_pre_slack(b, ea_d, ea_s, e0, half0, side0):
    """Exact (finite-deformation) statics of the braced square with both braces taut, as a
    function of the current half-length b of the brace 1-3 (see the test's docstring).
    Returns (P, N_02, N_13, N_side)."""
    n13 = ea_d * (b / half0 - 1.0 + e0)
    side = ea_s / (ea_s / side0 + n13 / (2.0 * b))  # EA_s (c / c0 - 1) = -N_13 c / (2 b)
    a = np.sqrt(side**2 - b**2)
    n02 = ea_d * (a / half0 - 1.0 + e0)
    return n02 - n13 * a / b, n02, n13, -n13 * side / (2.0 * b)


def test_tension_only_brace_goes_slack_inside_a_newton_increment():
    """A square of side L (4 pin-jointed bars, EA_s = 10 EA_d, compression allowed) braced by
    two crossing tension-only braces (EA_d, prestrain eps0 = -e0, the default slack smoothing
    delta = 1e-4), pulled apart along the brace 0-2 by P (node 0 pinned, node 2 on a roller,
    all z held).  By the two mirror symmetries the square stays a rhombus of half-diagonals
    a (along 0-2) and b; with c = sqrt(a^2 + b^2) the side length, equilibrium of node 3 and
    node 2 in the deformed geometry (method of joints) gives, exactly,

        N_side = -N_13 c / (2 b),        P = N_02 - N_13 a / b,

    with N_02 = EA_d (a / a0 - 1 + e0), N_13 = EA_d (b / b0 - 1 + e0), N_side = EA_s (c / L - 1),
    a0 = b0 = L / sqrt(2): for a given b these give c, a and P explicitly
    (`_braced_square_pre_slack`), inverted for b by bracketing.  Brace 1-3 goes slack
    (N_13 = 0) where b = b0 (1 - e0); then N_side = 0, c = L and

        P* = EA_d (sqrt(2 - (1 - e0)^2) - 1 + e0).

    Beyond it the structure is determinate: N_02 = P, N_side = 0, N_13 = 0, exactly.
    The smoothing rounds the kink over 0 < x < delta (x the elastic strain) and changes the
    law by at most EA_d delta / 2 (truss.py); beyond the band it is the exact law with the
    prestrain e0 - delta / 2.  So while both braces are taut beyond the band every member
    force must match that shifted closed form to 1e-8, and the exact-law closed form within
    EA_d delta / 2 = 1.75 pN (the shift of the self-stress is a fraction
    sqrt(2) EA_s / (EA_d + sqrt(2) EA_s) = 0.93 of it in the braces, and reaches the sides
    with the factor c / (2 b) ~ 0.7: measured 1.64 pN and 1.16 pN).  P rises to 1.5 P* in
    one step of several increments, and one increment must take brace 1-3 from taut
    beyond the band (x >= delta) to slack (x < 0)."""
    ea_d, ea_s, e0, delta, side0 = 3.5e4, 3.5e5, 0.01, 1e-4, 2.0
    half0 = side0 / np.sqrt(2.0)
    x0 = np.array([[-half0, 0.0, 0.0], [0.0, -half0, 0.0], [half0, 0.0, 0.0], [0.0, half0, 0.0]])
    dm = DofMap(4, [])
    sides = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    braces = np.array([[0, 2], [1, 3]])
    frame = TrussElementSet("frame", sides, x0, dm.solid_element_dofs(sides), ea_s, 0.0, tension_only=False)
    bracing = TrussElementSet("braces", braces, x0, dm.solid_element_dofs(braces), ea_d, -e0,
                              slack_smoothing_strain=delta)
    p_star = ea_d * (np.sqrt(2.0 - (1.0 - e0) ** 2) - 1.0 + e0)
    assert _braced_square_pre_slack(half0 * (1 - e0), ea_d, ea_s, e0, half0, side0)[0] == pytest.approx(p_star, rel=1e-12)
    p_max = 1.5 * p_star
    held = [0, 1, 7, 2, 5, 8, 11]  # node 0 x, y; node 2 y; every z
    steps = [LoadStep("prestress", dirichlet=[Dirichlet(held, 0.0)], n_increments=1),
             LoadStep("pull", dirichlet=[Dirichlet(held, 0.0)], forces=[NodalForce([6], p_max)], n_increments=5)]
    seen = []

    def record(rec, state, result):
        if rec["step"] == "pull":
            out_b, out_f = bracing.outputs(state, result.load), frame.outputs(state, result.load)
            seen.append((rec["load_fraction"], out_b["force_pN"].copy(), out_b["strain_eng"] + e0,
                         out_f["force_pN"].copy()))

    res = solve([frame, bracing], dm, State.initial(x0, 0), steps,
                SolverOptions(linear_solver="superlu", rtol=1e-10), on_increment=record)
    assert res.complete

    bound = 0.5 * ea_d * delta
    n_taut = n_slack = 0
    for lam, n_brace, x_brace, n_side in seen:
        p = lam * p_max
        if x_brace[1] >= delta:  # both braces taut beyond the band
            n_taut += 1
            assert p < p_star
            b = brentq(lambda b: _braced_square_pre_slack(b, ea_d, ea_s, e0, half0, side0)[0] - p,
                       half0 * (1 - e0), half0)
            _, n02, n13, ns = _braced_square_pre_slack(b, ea_d, ea_s, e0, half0, side0)
            np.testing.assert_array_less(np.abs(n_brace - [n02, n13]), bound)
            np.testing.assert_array_less(np.abs(n_side - ns), bound)
            # the smoothed law beyond its band = the exact law with prestrain e0 - delta / 2
            e_eq = e0 - delta / 2
            b = brentq(lambda b: _braced_square_pre_slack(b, ea_d, ea_s, e_eq, half0, side0)[0] - p,
                       half0 * (1 - e_eq), half0)
            _, n02, n13, ns = _braced_square_pre_slack(b, ea_d, ea_s, e_eq, half0, side0)
            np.testing.assert_allclose(n_brace, [n02, n13], rtol=1e-8)
            np.testing.assert_allclose(n_side, ns, rtol=1e-8)
        elif x_brace[1] < 0.0:  # brace 1-3 slack: determinate, N_02 = P, sides and brace 1-3 unloaded
            n_slack += 1
            assert p > p_star
            assert n_brace[0] == pytest.approx(p, rel=1e-8)
            assert n_brace[1] == 0.0
            assert np.abs(n_side).max() <= 1e-8 * p
        else:
            assert abs(n_brace[1]) <= bound  # inside the band: within the smoothing's bound of 0
    assert n_taut >= 1 and n_slack >= 1
    # the switch falls inside one increment: taut beyond the band at its start, slack at its end
    strains = [x[1] for _, _, x, _ in seen]
    assert any(s0 >= delta and s1 < 0.0 for s0, s1 in zip(strains[:-1], strains[1:]))


# ---------------------------------------------------------------------------------------------
def elastica_pinned_column(ratio):
    """Post-buckled pinned-pinned elastica at P = ratio P_E, P_E = pi^2 EI / L^2 (Timoshenko &
    Gere, Theory of Elastic Stability, 2nd ed., section 2.7): with k = sin(alpha / 2), alpha
    the end slope, P / P_E = (2 K(k) / pi)^2; the chord between the ends is L (2 E(k) / K(k) - 1)
    and the midspan deflection 2 k / sqrt(P / EI) = k L / K(k).  Returns
    (end shortening / L, midspan deflection / L, alpha)."""
    m = brentq(lambda m: 2.0 * ellipk(m) / np.pi - np.sqrt(ratio), 0.0, 0.999)  # m = k^2
    k, K, E = np.sqrt(m), ellipk(m), ellipe(m)
    return 2.0 - 2.0 * E / K, k / K, 2.0 * np.arcsin(k)


def test_pinned_elastica_reference_values():
    # Timoshenko & Gere, Table 2-1 (pinned column): alpha = 60 deg at P / P_E = 1.152,
    # alpha = 120 deg at 1.884; and the small-k limit P / P_E = 1 + k^2 / 2 + ...
    for alpha_deg, ratio in ((60.0, 1.152), (120.0, 1.884)):
        k = np.sin(np.radians(alpha_deg) / 2.0)
        assert (2.0 * ellipk(k**2) / np.pi) ** 2 == pytest.approx(ratio, abs=1e-3)
    short, mid, alpha = elastica_pinned_column(1.0 + 0.5e-6)
    assert alpha == pytest.approx(2.0e-3, rel=1e-3)
    assert mid == pytest.approx(2e-3 / np.pi, rel=1e-3)  # k / K(0) = 2 k / pi


def test_post_buckled_column_follows_the_elastica():
    """A straight pinned-pinned microtubule column (L = 10 um, 40 elements, kept planar:
    z and the rotations about x and y held) is pushed onto its buckled branch by a small
    midspan force Q = 0.05 P_E together with the axial load 1.1 P_E; Q is then removed at
    1.1 P_E and the axial load raised to 1.3 and 1.5 P_E.  At each level the perfect column's
    end shortening, midspan deflection and end rotation must be the elastica's
    (`elastica_pinned_column`) within 1%: the mesh error is O(h^2) (measured 0.5%, 0.2%,
    0.1% in the shortening at 1.1, 1.3, 1.5 P_E with 40 elements, 2% with 20, 0.13% with
    80); the axial strain P / EA ~ 1e-5 of the extensible beam is negligible."""
    n_el, L = 40, 10.0
    sec = tube_section(D_OUT, D_IN)
    s = np.linspace(0.0, L, n_el + 1)
    x0 = np.stack([s, 0 * s, 0 * s], axis=1)
    nodes = np.arange(n_el + 1)
    dm = DofMap(n_el + 1, nodes)
    conn = np.stack([nodes[:-1], nodes[1:]], axis=1)
    beams = BeamElementSet("mt", conn, x0, dm.beam_element_dofs(conn), dm.rot_index_of_node[conn], E_MT, E_MT / 2.6,
                           sec.area_um2, sec.second_moment_um4, sec.polar_moment_um4)
    EI = beams.EI_pN_um2[0]
    P_E = np.pi**2 * EI / L**2
    planar = np.concatenate([dm.translation_dofs(nodes)[:, 2], dm.rotation_dofs(nodes)[:, :2].ravel()])
    pins = np.concatenate([dm.translation_dofs(0)[:2], [dm.translation_dofs(n_el)[1]], planar])
    end_x = int(dm.translation_dofs(n_el)[0])
    mid_y = int(dm.translation_dofs(n_el // 2)[1])
    ratios = (1.1, 1.3, 1.5)
    bc = [Dirichlet(pins, 0.0)]
    steps = [LoadStep("perturbed", dirichlet=bc, forces=[NodalForce([end_x, mid_y], [-ratios[0] * P_E, 0.05 * P_E])],
                      n_increments=10)]
    steps += [LoadStep(f"P={r}", dirichlet=bc, forces=[NodalForce([end_x], [-r * P_E])], n_increments=4)
              for r in ratios]
    got = {}

    def record(rec, state, result):
        if rec["step_index"] >= 1 and rec["load_fraction"] >= 1.0 - 1e-12:
            got[ratios[rec["step_index"] - 1]] = (state.u_um.copy(), state.rot[0].copy(), result.f_ext.copy())

    res = solve([beams], dm, State.initial(x0, dm.n_rot), steps,
                SolverOptions(linear_solver="superlu", rtol=1e-7, etol=0.0), on_increment=record)
    assert res.complete
    for r in ratios:
        u, rot0, f_ext = got[r]
        assert f_ext[mid_y] == 0.0 and f_ext[end_x] == pytest.approx(-r * P_E, rel=1e-12)
        shortening, midspan, alpha = elastica_pinned_column(r)
        assert -u[n_el, 0] / L == pytest.approx(shortening, rel=1e-2)
        assert u[n_el // 2, 1] / L == pytest.approx(midspan, rel=1e-2)  # on the side Q pushed to
        assert np.arctan2(rot0[1, 0], rot0[0, 0]) == pytest.approx(alpha, rel=1e-2)  # about +z at x = 0
        assert np.abs(u[:, 2]).max() == 0.0
