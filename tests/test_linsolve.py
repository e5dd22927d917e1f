"""The linear solvers on one small sparse system (endopipe.fem.linsolve)."""
import os

import numpy as np
import pytest

from endopipe.fem.assembly import SparsePattern
from endopipe.fem.linsolve import LinearSolverError, make_linear_solver


def chain_system(n_el=400, seed=0):
    """A chain of 2-node springs with random stiffnesses, grounded at every node (SPD)."""
    rng = np.random.default_rng(seed)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    pattern = SparsePattern([conn], n_el + 1)
    k = rng.uniform(1.0, 2.0, n_el)
    ke = k[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]) + 0.01 * np.eye(2)
    return pattern, ke, rng.standard_normal(n_el + 1)


@pytest.mark.parametrize("name", ["superlu", "pardiso", "pardiso-krylov", "pardiso-reuse", "pardiso-single",
                                  "pardiso-single-reuse", "pardiso-unsymmetric"])
def test_every_solver_solves_the_same_system(name):
    pattern, ke, b = chain_system()
    data = pattern.assemble_matrix_data([ke])
    x = make_linear_solver(name).solve(pattern, data, b)
    assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-10 * np.linalg.norm(b)


def test_reuse_factorises_once_for_nearby_matrices_and_again_after_a_big_change():
    pattern, ke, b = chain_system()
    solver = make_linear_solver("pardiso-reuse")
    for scale in (1.0, 1.001, 1.002, 1.003):  # a Newton sequence: the tangent drifts a little
        data = pattern.assemble_matrix_data([ke * scale])
        x = solver.solve(pattern, data, b)
        assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-6 * np.linalg.norm(b)
    assert solver.solves == 4 and solver.factorisations <= 1
    rng = np.random.default_rng(1)
    wild = ke * rng.uniform(0.01, 100.0, (len(ke), 1, 1))  # a different matrix on the same pattern
    data = pattern.assemble_matrix_data([wild])
    x = solver.solve(pattern, data, b)
    assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-6 * np.linalg.norm(b)


def test_krylov_reuses_a_factorisation_until_gmres_misses_or_the_dirichlet_rows_change():
    pattern, ke, b = chain_system()
    solver = make_linear_solver("pardiso-krylov")
    for scale in (1.0, 1.001, 1.002):  # a Newton sequence: the tangent drifts a little
        data = pattern.assemble_matrix_data([ke * scale])
        x = solver.solve(pattern, data, b)
        assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1.01 * solver.rtol * np.linalg.norm(b)
    assert (solver.solves, solver.factorisations, solver.krylov_solves) == (3, 1, 2)
    # a node constrained now (its row and column zeroed, unit diagonal): factorise at once
    constrained = np.zeros(pattern.n_dofs, dtype=bool)
    constrained[7] = True
    data = pattern.dirichlet_data(pattern.assemble_matrix_data([ke * 1.003]), constrained, 1.0)
    x = solver.solve(pattern, data, b)
    assert solver.factorisations == 2 and np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-10 * np.linalg.norm(b)
    # a different matrix on the same pattern: GMRES misses the tolerance, so it factorises
    rng = np.random.default_rng(1)
    data = pattern.dirichlet_data(pattern.assemble_matrix_data([ke * rng.uniform(0.01, 100.0, (len(ke), 1, 1))]),
                                  constrained, 1.0)
    x = solver.solve(pattern, data, b)
    assert solver.factorisations == 3 and np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-10 * np.linalg.norm(b)


def weakly_grounded_chain(ground, n_el=400, seed=0):
    """A chain of springs grounded by `ground` at every node: condition number about 3.6 / ground."""
    rng = np.random.default_rng(seed)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    pattern = SparsePattern([conn], n_el + 1)
    k = rng.uniform(1.0, 2.0, n_el)
    ke = k[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]) + ground * np.eye(2)
    return pattern, pattern.assemble_matrix_data([ke]), rng.standard_normal(n_el + 1)


def test_single_precision_factorisation_is_refined_to_double_precision_accuracy():
    # condition number 3.6e6: a float32 solve alone leaves ~1e-4; refined, the residual is
    # within a few times what the double-precision solve leaves (1e-12 here)
    pattern, data, b = weakly_grounded_chain(1e-6)
    solver = make_linear_solver("pardiso-single")
    x = solver.solve(pattern, data, b)
    assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-11 * np.linalg.norm(b)
    assert solver.refinement_steps >= 2 and solver.double_fallbacks == 0


def test_single_precision_falls_back_to_double_where_refinement_stalls():
    # condition number 3.6e8, beyond float32 (1 / eps = 1.7e7): refinement stalls, so the matrix is
    # factorised in double precision and the answer is pardiso's
    pattern, data, b = weakly_grounded_chain(1e-8)
    solver = make_linear_solver("pardiso-single")
    x = solver.solve(pattern, data, b)
    x_double = make_linear_solver("pardiso").solve(pattern, data, b)
    assert solver.double_fallbacks == 1 and solver.factorisations == 2
    np.testing.assert_allclose(x, x_double, rtol=1e-12, atol=0)


def test_single_precision_reuse_solves_nearby_matrices_on_the_old_factor_to_full_accuracy():
    """pardiso-single-reuse: a drifting tangent, and one with a node newly constrained (contact),
    is solved by GMRES on the first factor, to the accuracy of a fresh single-precision solve
    (1e-12 of b, where pardiso-krylov stops at 1e-4); more changed Dirichlet rows than
    MAX_CHANGED_ROWS, or a different matrix, are factorised anew."""
    pattern, ke, b = chain_system()
    solver = make_linear_solver("pardiso-single-reuse")
    constrained = np.zeros(pattern.n_dofs, dtype=bool)

    def solved(scale, elements=None):
        data = pattern.dirichlet_data(pattern.assemble_matrix_data([ke * scale if elements is None else elements]),
                                      constrained, 1.0)
        x = solver.solve(pattern, data, b)
        return np.linalg.norm(pattern.matrix(data) @ x - b) / np.linalg.norm(b)

    for scale in (1.0, 1.001, 1.002):  # a Newton sequence: the tangent drifts a little
        assert solved(scale) <= 1.01e-12
    constrained[7] = True  # a node constrained now
    assert solved(1.003) <= 1.01e-12
    assert (solver.solves, solver.factorisations, solver.krylov_solves) == (4, 1, 3)
    constrained[100:100 + solver.MAX_CHANGED_ROWS + 1] = True  # a large contact change
    assert solved(1.004) <= 1e-11 and solver.factorisations == 2
    rng = np.random.default_rng(1)  # a different matrix on the same pattern: GMRES misses, so it factorises
    assert solved(None, ke * rng.uniform(0.01, 100.0, (len(ke), 1, 1))) <= 1e-11
    assert solver.factorisations == 3 and solver.krylov_solves == 3


def test_single_precision_reuse_never_reuses_a_factor_that_fell_back_to_double():
    pattern, data, b = weakly_grounded_chain(1e-8)  # refinement stalls: double precision
    solver = make_linear_solver("pardiso-single-reuse")
    x_double = make_linear_solver("pardiso").solve(pattern, data, b)
    for _ in range(2):
        np.testing.assert_allclose(solver.solve(pattern, data, b), x_double, rtol=1e-12, atol=0)
    assert solver.double_fallbacks == 2 and solver.krylov_solves == 0


def test_unknown_solver_and_singular_matrix():
    with pytest.raises(ValueError, match="unknown linear solver"):
        make_linear_solver("mumps")
    pattern, ke, b = chain_system(10)
    data = pattern.assemble_matrix_data([np.zeros_like(ke)])
    with pytest.raises(LinearSolverError):
        make_linear_solver("superlu").solve(pattern, data, b)


@pytest.mark.parametrize("name", ["pardiso-single", "pardiso-single-reuse"])
def test_refined_solvers_stop_at_the_accuracy_the_caller_asks_for(name):
    """solve(..., rtol): a refined solve stops once ||b - K x|| <= rtol ||b|| (an inexact Newton
    step), with fewer refinement steps than to the full 1e-12, and never stops before 1e-12
    when asked for more.  Condition number 3.6e6: one float32 solve leaves about 1e-4."""
    pattern, data, b = weakly_grounded_chain(1e-6)
    loose, full, beyond = make_linear_solver(name), make_linear_solver(name), make_linear_solver(name)
    x = loose.solve(pattern, data, b, rtol=1e-6)
    ratio = np.linalg.norm(pattern.matrix(data) @ x - b) / np.linalg.norm(b)
    assert 1e-12 < ratio <= 1e-6
    full.solve(pattern, data, b)
    assert loose.refinement_steps < full.refinement_steps
    x = beyond.solve(pattern, data, b, rtol=1e-20)
    assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1e-11 * np.linalg.norm(b)
    assert beyond.refinement_steps == full.refinement_steps and beyond.double_fallbacks == 0


def test_single_precision_reuse_gmres_stops_at_the_accuracy_the_caller_asks_for():
    """GMRES on the old factor: to rtol = 1e-4 it needs fewer iterations than to 1e-12, and the
    true residual meets what was asked."""
    pattern, ke, b = chain_system()
    iterations = {}
    for rtol in (None, 1e-4):
        solver = make_linear_solver("pardiso-single-reuse")
        solver.solve(pattern, pattern.assemble_matrix_data([ke]), b)
        data = pattern.assemble_matrix_data([ke * np.linspace(1.0, 1.2, len(ke))[:, None, None]])
        x = solver.solve(pattern, data, b, rtol=rtol)
        assert solver.krylov_solves == 1
        assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1.01 * (rtol or 1e-12) * np.linalg.norm(b)
        iterations[rtol] = solver.krylov_iterations
    assert iterations[1e-4] < iterations[None], iterations


def test_single_precision_reuse_factorises_after_a_gmres_solve_that_went_stale():
    """A GMRES solve on the old factor that needed more than STALE_AFTER iterations (a tangent
    drifted 2x across the chain) is kept, but the next solve factorises instead of running
    GMRES on that factor again; one that needed few leaves the factor in use."""
    pattern, ke, b = chain_system()
    for drift, factorises_next in ((1.01, False), (2.0, True)):
        solver = make_linear_solver("pardiso-single-reuse")
        solver.solve(pattern, pattern.assemble_matrix_data([ke]), b)
        data = pattern.assemble_matrix_data([ke * np.linspace(1.0, drift, len(ke))[:, None, None]])
        solver.solve(pattern, data, b)
        assert solver.krylov_solves == 1 and solver.factorisations == 1
        assert (solver.krylov_iterations > solver.STALE_AFTER) == factorises_next
        x = solver.solve(pattern, data, b)
        assert solver.factorisations == 1 + factorises_next
        assert np.linalg.norm(pattern.matrix(data) @ x - b) <= 1.01e-12 * np.linalg.norm(b)


def test_pardiso_solvers_do_not_search_the_file_system_for_mkl(monkeypatch):
    """Making a PARDISO solver tells pypardiso where libmkl_rt is (PYPARDISO_MKL_RT, from the
    mkl package's file list), so that no PyPardisoSolver() searches sys.prefix/lib recursively
    for it (0.9 s each, two per Newton solve); the library it loads is that one."""
    import glob

    from endopipe.fem.linsolve import _mkl_runtime_library

    path = _mkl_runtime_library()
    if path is None:
        pytest.skip("MKL does not come from the mkl package here")
    monkeypatch.delenv("PYPARDISO_MKL_RT", raising=False)

    def searched(*args, **kwargs):
        raise AssertionError(f"searched the file system for MKL: glob{args}")

    monkeypatch.setattr(glob, "glob", searched)
    solver = make_linear_solver("pardiso-single")
    assert solver.name == "pardiso-single"  # not the SuperLU fallback
    assert os.path.samefile(solver._handle.libmkl._name, path)


def test_solve_with_last_factor_estimates_on_the_factor_of_the_last_solve():
    """solve_with_last_factor: one unrefined float32 solve on the last solve's factorisation
    (close to the refined solution of that matrix); None when the last solve was GMRES on an
    older factor (pardiso-single-reuse), whose matrix is not the one factorised."""
    pattern, ke, b = chain_system()
    data = pattern.assemble_matrix_data([ke])
    for name in ("pardiso-single", "pardiso-single-reuse"):
        solver = make_linear_solver(name)
        x = solver.solve(pattern, data, b)
        estimate = solver.solve_with_last_factor(b)
        assert np.linalg.norm(estimate - x) <= 1e-5 * np.linalg.norm(x)
    solver.solve(pattern, pattern.assemble_matrix_data([ke * 1.001]), b)  # GMRES on the first factor
    assert solver.krylov_solves == 1 and solver.solve_with_last_factor(b) is None
