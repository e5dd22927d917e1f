"""Sparse direct solvers behind one interface.

`make_linear_solver(name)` returns an object with `solve(pattern, data, rhs) -> x`, where
`data` is the CSR data of the full (Dirichlet-modified) tangent on `pattern`
(`endopipe.fem.assembly.SparsePattern`).  Solvers:

- "pardiso": MKL PARDISO, real symmetric indefinite (mtype -2, Bunch-Kaufman pivoting with
  perturbation) on the upper triangle of (K + K^T)/2.  The symbolic analysis (fill-reducing
  ordering) is done once per pattern and reused; each Newton iteration only factorises and
  solves.  The symmetrised beam tangent is exact at equilibrium (the corotational tangent's
  skew part vanishes there), so Newton stays quadratic near the solution.
- "pardiso-reuse": as "pardiso", but a Newton iteration first tries the last factorisation as a
  preconditioner of CGS (PARDISO iparm[3] = 61: relative residual 1e-6) and factorises anew only
  when that fails; the tangent changes little from one iteration to the next, so most solves
  cost a few triangular solves instead of a factorisation.  Every solution is checked
  (||K x - b|| <= 1e-6 ||b||, else refactorised), and Newton's own residual test is unchanged.
- "pardiso-krylov": as "pardiso", but a solve first runs GMRES preconditioned by the last
  factorisation, to ||K x - b|| <= 1e-4 ||b|| (inexact Newton), and factorises only when GMRES
  misses that in 12 iterations or the set of Dirichlet rows (contact) changed.
- "pardiso-unsymmetric": PARDISO real unsymmetric (mtype 11) on the full matrix.
- "superlu": scipy's SuperLU on the full matrix (always available; slow beyond ~50k DOFs).

The default is chosen by measurement (docs/solver.md, benchmarks/bench_linear_solvers.py).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class LinearSolverError(RuntimeError):
    """The factorisation failed or returned a non-finite solution."""


class SuperLUSolver:
    name = "superlu"

    def __init__(self):
        self.solves = 0
        self.factorisations = 0  # every solve factorises

    def solve(self, pattern, data, rhs):
        self.solves += 1
        self.factorisations += 1
        a = pattern.matrix(data).tocsc()
        try:
            x = spla.splu(a, permc_spec="COLAMD").solve(rhs)
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise LinearSolverError(f"SuperLU: {exc}") from exc
        return _checked(x, self.name)


class PardisoSolver:
    """MKL PARDISO through pypardiso's ctypes binding, with the analysis kept per pattern."""

    # CGS stopping criterion of "pardiso-reuse" (iparm[3] = 10 L + 1: relative residual 10^-L)
    REUSE_TOLERANCE_EXPONENT = 6

    def __init__(self, symmetric: bool = True, reuse_factorization: bool = False):
        import pypardiso  # noqa: F401  (import error -> caller falls back)

        self.symmetric = symmetric
        self.reuse = reuse_factorization
        self.name = ("pardiso-reuse" if reuse_factorization else "pardiso") if symmetric else "pardiso-unsymmetric"
        self._solver = pypardiso.PyPardisoSolver(mtype=-2 if symmetric else 11)
        self._analysed_for = None
        self._factorised = None  # the (upper-triangle) matrix whose factorisation PARDISO holds
        self.factorisations = 0  # "pardiso-reuse": solves that factorised (the others reused a factorisation)
        self.solves = 0
        if reuse_factorization:
            # iparm[0] = 1: PARDISO reads every iparm, so MKL's defaults for real symmetric indefinite
            # matrices are written out (nested-dissection ordering, pivot perturbation 1e-8,
            # Bunch-Kaufman pivoting, no scaling or matching), plus the CGS setting.
            ip = self._solver.iparm
            ip[:] = 0
            ip[0], ip[1], ip[9], ip[17], ip[20] = 1, 2, 8, -1, 1
            ip[3] = 10 * self.REUSE_TOLERANCE_EXPONENT + 1

    def _matrix(self, pattern, data):
        if self.symmetric:
            return pattern.symmetric_upper(data)
        return pattern.matrix(data)

    def solve(self, pattern, data, rhs):
        a = self._matrix(pattern, data)
        a.sort_indices()
        s = self._solver
        s._check_A(a)
        b = np.asfortranarray(np.asarray(rhs, dtype=np.float64).reshape(-1, 1))
        try:
            if self._analysed_for is not pattern:
                if self._analysed_for is not None:
                    s.free_memory(everything=True)
                s.set_phase(11)
                s._call_pardiso(a, b)
                self._analysed_for = pattern
            s.set_phase(23)
            x = s._call_pardiso(a, b).ravel()
            if not self.reuse:
                self._factorised = a
            self.solves += 1
            if self.reuse:
                if s.iparm[19] <= 0 or not self._accurate(a, x, b):
                    # CGS did not converge on the old factorisation: factorise this matrix
                    ip3 = s.iparm[3]
                    s.iparm[3] = 0
                    s.set_phase(22)
                    s._call_pardiso(a, b)
                    s.set_phase(33)
                    x = s._call_pardiso(a, b).ravel()
                    s.iparm[3] = ip3
                    self._factorised = a
                    self.factorisations += 1
            else:
                self.factorisations += 1
        except Exception as exc:  # PyPardisoError carries MKL's error code
            self._analysed_for = None
            self._factorised = None
            raise LinearSolverError(f"PARDISO: {exc}") from exc
        return _checked(x, self.name)

    def solve_with_factorisation(self, rhs: np.ndarray) -> np.ndarray:
        """x = F^-1 rhs with the factorisation of the last matrix factorised (no new factorisation)."""
        if self._factorised is None:
            raise LinearSolverError("PARDISO: no factorisation to reuse")
        s = self._solver
        s.set_phase(33)
        b = np.asfortranarray(np.asarray(rhs, dtype=np.float64).reshape(-1, 1))
        return s._call_pardiso(self._factorised, b).ravel()

    def _accurate(self, a, x, b) -> bool:
        """||A x - b|| <= 10^-L ||b|| for the matrix PARDISO solved (the upper triangle `a` of the
        symmetrised tangent)."""
        r = _symmetric_from_upper(a) @ x - b.ravel()
        return bool(np.linalg.norm(r) <= 10.0 ** -self.REUSE_TOLERANCE_EXPONENT * max(np.linalg.norm(b), 1e-300))

    def __del__(self):
        try:
            if self._analysed_for is not None:
                self._solver.free_memory(everything=True)
        except Exception:
            pass


class KrylovPardisoSolver:
    """GMRES preconditioned by the last PARDISO factorisation; factorises only when that fails.

    A Newton iteration's tangent differs from the one factorised a few iterations before by a
    small change (contact rows, slack trusses, the geometric stiffness), so F_old^-1 is a good
    preconditioner: GMRES (right-preconditioned, restart `max_krylov`) usually reaches
    ||K x - b|| <= rtol ||b|| in a few applications of F_old^-1 (two triangular solves each),
    far cheaper than a factorisation.  When it does not within `max_krylov` iterations, or the
    pattern or the set of Dirichlet rows (contact) changed, the matrix is factorised and solved
    directly, as "pardiso" does.  The matrix is the symmetrised tangent (K + K^T)/2, exactly as
    "pardiso" solves it; the true residual of every Krylov solution is checked.  Newton's own
    convergence test is unchanged (inexact Newton), so a run converges to the same tolerance;
    where the contact active set is path-dependent, the slightly different iterates can settle
    another set (docs/solver.md).  It pays from about 40k DOFs on (README, Performance).
    """

    def __init__(self, rtol: float = 1e-4, max_krylov: int = 12):
        self.name = "pardiso-krylov"
        self.rtol = float(rtol)
        self.max_krylov = int(max_krylov)
        self._direct = PardisoSolver(symmetric=True)
        self._pattern = None
        self._constrained = None
        self._off_diagonal_for = None
        self.factorisations = 0
        self.solves = 0
        self.krylov_solves = 0
        self.krylov_iterations = 0

    def solve(self, pattern, data, rhs):
        self.solves += 1
        b = np.asarray(rhs, dtype=np.float64)
        constrained = self._dirichlet_rows(pattern, data)
        # a changed set of Dirichlet rows (contact) is a change of rank = the rows changed,
        # which GMRES would need as many iterations to resolve: factorise at once
        if self._pattern is pattern and np.array_equal(constrained, self._constrained):
            a = pattern.symmetric_upper(data)
            x = self._gmres(a, b)
            if x is not None:
                self.krylov_solves += 1
                return _checked(x, self.name)
        x = self._direct.solve(pattern, data, rhs)
        self._pattern, self._constrained = pattern, constrained
        self.factorisations += 1
        return x

    def _dirichlet_rows(self, pattern, data) -> np.ndarray:
        """Rows whose off-diagonal entries are all zero (the Dirichlet rows of the modified tangent)."""
        if self._off_diagonal_for is not pattern:
            self._off_diagonal = np.flatnonzero(pattern.row != pattern.col)
            self._off_diagonal_rows = pattern.row[self._off_diagonal]
            self._off_diagonal_for = pattern
        coupled = np.bincount(self._off_diagonal_rows, weights=(data[self._off_diagonal] != 0.0), minlength=pattern.n_dofs)
        return coupled == 0

    def _gmres(self, a, b: np.ndarray):
        """Right-preconditioned GMRES(m) from x = 0, one cycle; None if it misses rtol."""
        b_norm = np.linalg.norm(b)
        if b_norm == 0.0:
            return np.zeros_like(b)
        k = _symmetric_from_upper(a)
        m = self.max_krylov
        basis = np.empty((m + 1, b.size))
        z_basis = np.empty((m, b.size))
        hess = np.zeros((m + 1, m))
        basis[0] = b / b_norm
        target = self.rtol * b_norm
        for j in range(m):
            z_basis[j] = self._direct.solve_with_factorisation(basis[j])
            w = k @ z_basis[j]
            for i in range(j + 1):  # modified Gram-Schmidt
                hess[i, j] = basis[i] @ w
                w -= hess[i, j] * basis[i]
            hess[j + 1, j] = np.linalg.norm(w)
            e1 = np.zeros(j + 2)
            e1[0] = b_norm
            y, *_ = np.linalg.lstsq(hess[: j + 2, : j + 1], e1, rcond=None)
            self.krylov_iterations += 1
            if np.linalg.norm(hess[: j + 2, : j + 1] @ y - e1) <= target or hess[j + 1, j] <= 1e-300:
                x = y @ z_basis[: j + 1]
                if np.linalg.norm(k @ x - b) <= target * 1.01:  # the true residual, not the recursion's
                    return x
                return None
            basis[j + 1] = w / hess[j + 1, j]
        return None


def _symmetric_from_upper(a):
    """The full symmetric matrix whose upper triangle (CSR, as the symmetric solvers take it) is `a`."""
    return (a + a.T - sp.diags(a.diagonal())).tocsr()


def _checked(x: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(x)):
        raise LinearSolverError(f"{name} returned a non-finite solution (singular tangent?)")
    return x


AVAILABLE = ("pardiso", "pardiso-krylov", "pardiso-reuse", "pardiso-unsymmetric", "superlu")


def make_linear_solver(name: str = "pardiso"):
    """Solver by name; PARDISO falls back to SuperLU (with a warning) if MKL is missing."""
    if name not in AVAILABLE:
        raise ValueError(f"unknown linear solver {name!r}; choose one of {', '.join(AVAILABLE)}")
    if name.startswith("pardiso"):
        try:
            if name == "pardiso-krylov":
                return KrylovPardisoSolver()
            return PardisoSolver(symmetric=(name != "pardiso-unsymmetric"), reuse_factorization=(name == "pardiso-reuse"))
        except (ImportError, OSError) as exc:
            import warnings

            warnings.warn(f"PARDISO unavailable ({exc}); using SuperLU, which is much slower", RuntimeWarning)
            return SuperLUSolver()
    return SuperLUSolver()

