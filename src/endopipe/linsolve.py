"""Sparse direct solvers behind one interface.

`make_linear_solver(name)` returns an object with `solve(pattern, data, rhs) -> x`, where
`data` is the CSR data of the full (Dirichlet-modified) tangent on `pattern`
(`endopipe.assembly.SparsePattern`).  Solvers:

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
- "pardiso-unsymmetric": PARDISO real unsymmetric (mtype 11) on the full matrix.
- "superlu": scipy's SuperLU on the full matrix (always available; slow beyond ~50k DOFs).

The default is chosen by measurement (docs/solver.md, benchmarks/bench_linear_solvers.py).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse.linalg as spla


class LinearSolverError(RuntimeError):
    """The factorisation failed or returned a non-finite solution."""


class SuperLUSolver:
    name = "superlu"

    def solve(self, pattern, data, rhs):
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
                    self.factorisations += 1
            else:
                self.factorisations += 1
        except Exception as exc:  # PyPardisoError carries MKL's error code
            self._analysed_for = None
            raise LinearSolverError(f"PARDISO: {exc}") from exc
        return _checked(x, self.name)

    def _accurate(self, a, x, b) -> bool:
        """||A x - b|| <= 10^-L ||b|| for the matrix PARDISO solved (the upper triangle `a` of the
        symmetrised tangent)."""
        r = a @ x + a.T @ x - a.diagonal() * x - b.ravel()
        return bool(np.linalg.norm(r) <= 10.0 ** -self.REUSE_TOLERANCE_EXPONENT * max(np.linalg.norm(b), 1e-300))

    def __del__(self):
        try:
            if self._analysed_for is not None:
                self._solver.free_memory(everything=True)
        except Exception:
            pass


def _checked(x: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(x)):
        raise LinearSolverError(f"{name} returned a non-finite solution (singular tangent?)")
    return x


AVAILABLE = ("pardiso", "pardiso-reuse", "pardiso-unsymmetric", "superlu")


def make_linear_solver(name: str = "pardiso"):
    """Solver by name; PARDISO falls back to SuperLU (with a warning) if MKL is missing."""
    if name not in AVAILABLE:
        raise ValueError(f"unknown linear solver {name!r}; choose one of {', '.join(AVAILABLE)}")
    if name.startswith("pardiso"):
        try:
            return PardisoSolver(symmetric=(name != "pardiso-unsymmetric"), reuse_factorization=(name == "pardiso-reuse"))
        except (ImportError, OSError) as exc:
            import warnings

            warnings.warn(f"PARDISO unavailable ({exc}); using SuperLU, which is much slower", RuntimeWarning)
            return SuperLUSolver()
    return SuperLUSolver()
