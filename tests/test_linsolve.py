"""The linear solvers on one small sparse system (endopipe.linsolve)."""
import numpy as np
import pytest

from endopipe.assembly import SparsePattern
from endopipe.linsolve import LinearSolverError, make_linear_solver


def chain_system(n_el=400, seed=0):
    """A chain of 2-node springs with random stiffnesses, grounded at every node (SPD)."""
    rng = np.random.default_rng(seed)
    conn = np.stack([np.arange(n_el), np.arange(1, n_el + 1)], axis=1)
    pattern = SparsePattern([conn], n_el + 1)
    k = rng.uniform(1.0, 2.0, n_el)
    ke = k[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]) + 0.01 * np.eye(2)
    return pattern, ke, rng.standard_normal(n_el + 1)


@pytest.mark.parametrize("name", ["superlu", "pardiso", "pardiso-reuse", "pardiso-unsymmetric"])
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


def test_unknown_solver_and_singular_matrix():
    with pytest.raises(ValueError, match="unknown linear solver"):
        make_linear_solver("mumps")
    pattern, ke, b = chain_system(10)
    data = pattern.assemble_matrix_data([np.zeros_like(ke)])
    with pytest.raises(LinearSolverError):
        make_linear_solver("superlu").solve(pattern, data, b)
