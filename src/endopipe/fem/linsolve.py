"""Sparse direct solvers behind one interface.

`make_linear_solver(name)` returns an object with `solve(pattern, data, rhs, rtol=None) -> x`,
where `data` is the CSR data of the full (Dirichlet-modified) tangent on `pattern`
(`endopipe.fem.assembly.SparsePattern`).  `rtol`, when given, is the accuracy the caller needs,
||b - K x|| <= rtol ||b|| (an inexact Newton step, `SolverOptions.linear_forcing`): the refined
and Krylov solvers stop there (never before their own floor, 1e-12 for the refined ones), the
direct ones ignore it.  Solvers:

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
- "pardiso-single": as "pardiso", but the factorisation is computed in single precision (half
  the memory traffic and, with AVX-512, half the time) and the solution is refined in double
  precision, x <- x + F^-1 (b - K x), until ||b - K x|| <= 1e-12 ||b|| (mixed-precision iterative
  refinement: Moler, J. ACM 14 (1967) 316; Langou et al., SC'06).  A matrix whose refinement
  stalls above 1e-9 is factorised again in double precision, so every solution is as accurate
  as "pardiso"'s.
- "pardiso-single-reuse": as "pardiso-single", but a solve first runs GMRES preconditioned by the
  last single-precision factor, to the same 1e-12 of the right-hand side, and factorises only
  when GMRES would miss that in MAX_KRYLOV iterations, more than MAX_CHANGED_ROWS Dirichlet
  rows (contact) changed, or the solve before needed more than STALE_AFTER GMRES iterations.
  A triangular solve costs 1/20-1/60 of a factorisation, so a few dozen GMRES iterations are
  cheaper than one, and Newton's iterates are those of "pardiso-single" (to round-off).
  Opt-in: it pays on the continuum sphere, not on the cell models.
- "pardiso-unsymmetric": PARDISO real unsymmetric (mtype 11) on the full matrix.
- "superlu": scipy's SuperLU on the full matrix (always available; slow beyond ~50k DOFs).

The default is chosen by measurement (docs/solver.md, benchmarks/bench_linear_solvers.py).
"""
from __future__ import annotations

import functools
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class LinearSolverError(RuntimeError):
    """The factorisation failed or returned a non-finite solution."""


@functools.lru_cache(maxsize=1)
def _mkl_runtime_library() -> str | None:
    """The path of MKL's runtime library (libmkl_rt) installed with the `mkl` package, from
    the package's file list; None if that is not where MKL comes from."""
    from importlib import metadata

    try:
        files = metadata.files("mkl") or []
    except metadata.PackageNotFoundError:
        return None
    found = sorted((str(f.locate()) for f in files if f.name.startswith("libmkl_rt")), key=len)
    return next((os.path.realpath(p) for p in found if os.path.exists(p)), None)


def _import_pypardiso():
    """pypardiso, told where libmkl_rt is (PYPARDISO_MKL_RT) unless the environment says so.

    Where libmkl_rt is not on the linker's path (a pip-installed mkl), every
    PyPardisoSolver() -- and pypardiso's import, which makes one -- otherwise searches the
    whole of sys.prefix/lib for it: measured 0.9 s each, two per Newton solve and one per
    process, 4-10 s of a CI job (benchmarks/RESULTS.md, section 14).
    """
    if "PYPARDISO_MKL_RT" not in os.environ:
        path = _mkl_runtime_library()
        if path is not None:
            os.environ["PYPARDISO_MKL_RT"] = path
    import pypardiso

    return pypardiso


class SuperLUSolver:
    name = "superlu"

    def __init__(self):
        self.solves = 0
        self.factorisations = 0  # every solve factorises

    def solve(self, pattern, data, rhs, rtol=None):
        self.solves += 1
        self.factorisations += 1
        a = pattern.matrix(data).tocsc()
        try:
            x = spla.splu(a, permc_spec="COLAMD").solve(rhs)
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise LinearSolverError(f"SuperLU: {exc}") from exc
        return _checked(x, self.name)


# MKL PARDISO's defaults for real symmetric indefinite matrices, written out for the solvers that
# set iparm[0] = 1 (PARDISO then reads every iparm): nested-dissection ordering (iparm[1] = 2),
# pivot perturbation 1e-8 (iparm[9] = 8), the factor's nonzeros reported (iparm[17] = -1),
# Bunch-Kaufman pivoting (iparm[20] = 1), no scaling or matching
_SYMMETRIC_INDEFINITE_IPARM = {0: 1, 1: 2, 9: 8, 17: -1, 20: 1}


def _set_iparm(solver, settings: dict) -> None:
    """Zero pypardiso's iparm and write `settings` (0-based index -> value) into it."""
    solver.iparm[:] = 0
    for i, v in settings.items():
        solver.iparm[i] = v


class PardisoSolver:
    """MKL PARDISO through pypardiso's ctypes binding, with the analysis kept per pattern."""

    # CGS stopping criterion of "pardiso-reuse" (iparm[3] = 10 L + 1: relative residual 10^-L)
    REUSE_TOLERANCE_EXPONENT = 6

    def __init__(self, symmetric: bool = True, reuse_factorization: bool = False):
        pypardiso = _import_pypardiso()  # import error -> caller falls back

        self.symmetric = symmetric
        self.reuse = reuse_factorization
        self.name = ("pardiso-reuse" if reuse_factorization else "pardiso") if symmetric else "pardiso-unsymmetric"
        self._solver = pypardiso.PyPardisoSolver(mtype=-2 if symmetric else 11)
        self._analysed_for = None
        self._factorised = None  # the (upper-triangle) matrix whose factorisation PARDISO holds
        self.factorisations = 0  # "pardiso-reuse": solves that factorised (the others reused a factorisation)
        self.solves = 0
        if reuse_factorization:
            # MKL's defaults written out, plus the CGS setting
            _set_iparm(self._solver, {**_SYMMETRIC_INDEFINITE_IPARM, 3: 10 * self.REUSE_TOLERANCE_EXPONENT + 1})

    def _matrix(self, pattern, data):
        if self.symmetric:
            return pattern.symmetric_upper(data)
        return pattern.matrix(data)

    def solve(self, pattern, data, rhs, rtol=None):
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
        self._dirichlet_rows = _DirichletRows()
        self.factorisations = 0
        self.solves = 0
        self.krylov_solves = 0
        self.krylov_iterations = 0

    def solve(self, pattern, data, rhs, rtol=None):
        self.solves += 1
        b = np.asarray(rhs, dtype=np.float64)
        constrained = self._dirichlet_rows(pattern, data)
        # a changed set of Dirichlet rows (contact) is a change of rank = the rows changed,
        # which GMRES would need as many iterations to resolve: factorise at once
        if self._pattern is pattern and np.array_equal(constrained, self._constrained):
            a = pattern.symmetric_upper(data)
            x = self._gmres(a, b, self.rtol if rtol is None else max(rtol, self.rtol))
            if x is not None:
                self.krylov_solves += 1
                return _checked(x, self.name)
        x = self._direct.solve(pattern, data, rhs)
        self._pattern, self._constrained = pattern, constrained
        self.factorisations += 1
        return x

    def _gmres(self, a, b: np.ndarray, rtol: float):
        """GMRES(max_krylov) on the symmetrised tangent `a` (upper triangle), preconditioned by
        the last factorisation; None if it misses rtol."""
        k = _symmetric_from_upper(a)
        x, iterations = _right_preconditioned_gmres(k.__matmul__, self._direct.solve_with_factorisation, b,
                                                    rtol, self.max_krylov)
        self.krylov_iterations += iterations
        return x


class SinglePrecisionPardisoSolver:
    """PARDISO factorisation in single precision, refined to double-precision accuracy.

    The symmetrised tangent's upper triangle is factorised by PARDISO with iparm[27] = 1 (every
    array in float32); a solve is then refined in float64: x_0 = F^-1 b, x_{k+1} = x_k + F^-1 r_k
    with r_k = b - K x_k computed in double precision.  Each step costs two float32 triangular
    solves and one sparse product, against a factorisation saved.  The refinement stops at
    ||r|| <= REFINED_RTOL ||b||; if a step gains less than a factor STALL_RATIO while ||r|| is
    still above ACCEPTABLE_RTOL (a condition number near 1/eps_single = 1.7e7), or after
    MAX_REFINEMENTS steps, or if the single-precision factorisation fails, the matrix is
    factorised in double precision ("pardiso") instead and counted in `double_fallbacks`; only
    a failure of that one is raised.
    """

    REFINED_RTOL = 1e-12
    ACCEPTABLE_RTOL = 1e-9
    STALL_RATIO = 0.5
    MAX_REFINEMENTS = 10

    def __init__(self):
        import ctypes

        pypardiso = _import_pypardiso()  # import error -> caller falls back

        self.name = "pardiso-single"
        self._ctypes = ctypes
        self._handle = pypardiso.PyPardisoSolver(mtype=-2)
        _set_iparm(self._handle, {**_SYMMETRIC_INDEFINITE_IPARM, 27: 1})  # iparm[27] = 1: single precision
        self._double = PardisoSolver(symmetric=True)
        self._analysed_for = None
        # the factorisation the last solve left of its own matrix: "single", "double" (a
        # fallback) or None (none: a zero right-hand side, or GMRES on an older factor)
        self._last_factor = None
        self._index = None  # (ia, ja): 1-based int32 CSR indices of the pattern's upper triangle
        self._values32 = None
        self.solves = 0
        self.factorisations = 0  # single- and double-precision factorisations
        self.double_fallbacks = 0
        self.refinement_steps = 0

    def _call(self, phase: int, rhs32: np.ndarray) -> np.ndarray:
        """One PARDISO call on the float32 values held in self._values32."""
        ct = self._ctypes
        h = self._handle
        ia, ja = self._index
        x = np.zeros_like(rhs32)
        error = ct.c_int32(0)
        int_p = ct.POINTER(ct.c_int32)
        h._mkl_pardiso(h.pt.ctypes.data_as(ct.POINTER(h._pt_type[0])), ct.byref(ct.c_int32(1)),
                       ct.byref(ct.c_int32(1)), ct.byref(ct.c_int32(-2)), ct.byref(ct.c_int32(phase)),
                       ct.byref(ct.c_int32(ia.size - 1)), self._values32.ctypes.data_as(ct.c_void_p),
                       ia.ctypes.data_as(int_p), ja.ctypes.data_as(int_p), h.perm.ctypes.data_as(int_p),
                       ct.byref(ct.c_int32(1)), h.iparm.ctypes.data_as(int_p), ct.byref(ct.c_int32(0)),
                       rhs32.ctypes.data_as(ct.c_void_p), x.ctypes.data_as(ct.c_void_p), ct.byref(error))
        if error.value != 0:
            raise LinearSolverError(f"PARDISO (single precision), phase {phase}: MKL error {error.value}")
        return x

    def solve(self, pattern, data, rhs, rtol=None):
        a = pattern.symmetric_upper(data)
        a.sort_indices()
        return self._factorised_solution(pattern, data, rhs, a, rtol)

    def solve_with_last_factor(self, rhs: np.ndarray) -> np.ndarray | None:
        """x = F^-1 rhs with the factorisation of the last solve, unrefined (an estimate, e.g.
        of Newton's next correction); None if the last solve did not leave one."""
        if self._last_factor == "double":
            return self._double.solve_with_factorisation(rhs)
        if self._last_factor == "single":
            return self._call(33, np.asarray(rhs, dtype=np.float32)).astype(np.float64)
        return None

    def _target(self, rtol) -> float:
        """The relative residual a solve stops at: the caller's rtol, never below REFINED_RTOL."""
        return self.REFINED_RTOL if rtol is None else max(float(rtol), self.REFINED_RTOL)

    def _factorised_solution(self, pattern, data, rhs, a, rtol=None):
        """Factorise `a` (the sorted upper triangle of the symmetrised `data`) in single
        precision and refine, or fall back to double precision (see the class docstring)."""
        self.solves += 1
        self._last_factor = None
        b = np.asarray(rhs, dtype=np.float64).ravel()
        b_norm = np.linalg.norm(b)
        if b_norm == 0.0:
            return np.zeros_like(b)
        self._values32 = a.data.astype(np.float32)
        try:
            if self._analysed_for is not pattern:
                if self._analysed_for is not None:
                    self._handle.free_memory(everything=True)
                self._index = (a.indptr.astype(np.int32) + 1, a.indices.astype(np.int32) + 1)
                self._call(11, np.zeros(b.size, dtype=np.float32))
                self._analysed_for = pattern
            self._call(22, np.zeros(b.size, dtype=np.float32))
            self.factorisations += 1
            x = self._refined(a, b, b_norm, self._target(rtol))
        except LinearSolverError:
            # e.g. a zero pivot in single precision: the double-precision factorisation decides
            self._analysed_for = None
            x = None
        if x is None:
            self.double_fallbacks += 1
            self.factorisations += 1
            x = self._double.solve(pattern, data, rhs)
            self._last_factor = "double"
            return x
        self._last_factor = "single"
        return _checked(x, self.name)

    def _refined(self, a, b: np.ndarray, b_norm: float, target: float):
        """Iterative refinement in double precision on the single-precision factor, to
        ||r|| <= target ||b||; None if it stalls."""
        k_times = _symmetric_product(a)
        x = self._call(33, b.astype(np.float32)).astype(np.float64)
        previous = np.inf
        for step in range(self.MAX_REFINEMENTS + 1):
            r = b - k_times(x)
            ratio = np.linalg.norm(r) / b_norm
            if not np.isfinite(ratio):
                return None
            if ratio <= target:
                return x
            if ratio > self.STALL_RATIO * previous or step == self.MAX_REFINEMENTS:
                # stalled (or out of steps): accept only at working precision
                return x if ratio <= max(self.ACCEPTABLE_RTOL, target) else None
            previous = ratio
            x = x + self._call(33, r.astype(np.float32)).astype(np.float64)
            self.refinement_steps += 1
        return None  # not reached

    def __del__(self):
        try:
            if self._analysed_for is not None:
                self._handle.free_memory(everything=True)
        except Exception:
            pass


class ReusedSinglePrecisionPardisoSolver(SinglePrecisionPardisoSolver):
    """"pardiso-single", but a solve first tries the last single-precision factorisation.

    Where a Newton tangent differs little from the one factorised an iteration or two before,
    the old factor F_old preconditions the new matrix K well.  A solve runs right-preconditioned
    GMRES (K F_old^-1 y = b, x = F_old^-1 y, Arnoldi in double precision) to the same accuracy
    as "pardiso-single", ||b - K x|| <= REFINED_RTOL ||b|| (GMRES with a low-precision
    preconditioner: Carson and Higham, SIAM J. Sci. Comput. 40 (2018) A817).  When it misses
    that in MAX_KRYLOV iterations (or would, at its mean rate after RATE_AFTER), when more than
    MAX_CHANGED_ROWS Dirichlet rows (contact) changed since the factorisation, or when the
    pattern changed, the matrix is factorised and refined as by "pardiso-single"; after a
    GMRES solve that needed more than STALE_AFTER iterations, so is the next one.  Every
    solution is as accurate as "pardiso-single"'s (both stop at the caller's rtol, if given),
    so Newton takes the same iterates (to round-off); only the number of factorisations
    changes (`factorisations`, `krylov_solves`, `krylov_iterations`).  The continuum sphere's
    tangents qualify, the cell models' do not (filaments going slack or taut, contact):
    benchmarks/RESULTS.md, section 9.
    """

    # Measured on the continuum sphere (40k DOFs, 104 Newton iterations), counting a factorisation
    # as 57 triangular solves (as timed there): GMRES(12) on unchanged Dirichlet rows only 0.80 of
    # "pardiso-single"'s linear-solve work; GMRES(40) with up to 24-40 changed rows 0.63
    # (benchmarks/RESULTS.md, section 9)
    MAX_KRYLOV = 40
    MAX_CHANGED_ROWS = 40  # Dirichlet rows that may differ from the factorised matrix's
    RATE_AFTER = 8  # from this iteration on, a solve whose mean rate would miss gives up
    # a solve that took more GMRES iterations than this leaves the factor stale: the next solve
    # factorises (a factorisation costs about 20 triangular solves on the continuum sphere)
    STALE_AFTER = 10

    def __init__(self):
        super().__init__()
        self.name = "pardiso-single-reuse"
        self._factor_rows = None  # the Dirichlet rows of the matrix factorised last; None: no factor to reuse
        self._dirichlet_rows = _DirichletRows()
        self.krylov_solves = 0
        self.krylov_iterations = 0

    def solve(self, pattern, data, rhs, rtol=None):
        rows = self._dirichlet_rows(pattern, data)
        a = pattern.symmetric_upper(data)
        a.sort_indices()
        if (self._analysed_for is pattern and self._factor_rows is not None
                and np.count_nonzero(rows != self._factor_rows) <= self.MAX_CHANGED_ROWS):
            before = self.krylov_iterations
            try:
                x = self._gmres(a, np.asarray(rhs, dtype=np.float64).ravel(), self._target(rtol))
            except LinearSolverError:  # the old factor failed to solve: factorise this matrix
                x = None
            if x is not None:
                self.solves += 1
                self.krylov_solves += 1
                self._last_factor = None  # the factor is an older matrix's
                if self.krylov_iterations - before > self.STALE_AFTER:
                    self._factor_rows = None  # stale: the next solve factorises
                return _checked(x, self.name)
        fallbacks = self.double_fallbacks
        x = self._factorised_solution(pattern, data, rhs, a, rtol)
        # a single-precision factor that refined is kept (its values stay in self._values32)
        self._factor_rows = rows if self.double_fallbacks == fallbacks else None
        return x

    def _preconditioned(self, v: np.ndarray) -> np.ndarray:
        """F_old^-1 v in single precision (PARDISO holds the factor of self._values32)."""
        return self._call(33, v.astype(np.float32)).astype(np.float64)

    def _gmres(self, a, b: np.ndarray, target: float):
        """GMRES(MAX_KRYLOV) on the tangent `a` (upper triangle) preconditioned by the old
        factor, to ||r|| <= target ||b||; None if it misses (or would, at its mean rate after
        RATE_AFTER)."""
        x, iterations = _right_preconditioned_gmres(_symmetric_product(a), self._preconditioned, b,
                                                    target, self.MAX_KRYLOV,
                                                    give_up_after=self.RATE_AFTER)
        self.krylov_iterations += iterations
        return x


class _DirichletRows:
    """The Dirichlet rows of a modified tangent: rows whose off-diagonal entries are all zero
    (the off-diagonal positions are found once per pattern)."""

    def __init__(self):
        self._pattern = None

    def __call__(self, pattern, data) -> np.ndarray:
        if self._pattern is not pattern:
            self._off_diagonal = np.flatnonzero(pattern.row != pattern.col)
            self._off_diagonal_rows = pattern.row[self._off_diagonal]
            self._pattern = pattern
        coupled = np.bincount(self._off_diagonal_rows, weights=(data[self._off_diagonal] != 0.0),
                              minlength=pattern.n_dofs)
        return coupled == 0


def _right_preconditioned_gmres(k_times, precondition, b: np.ndarray, rtol: float, max_iterations: int,
                                give_up_after: int | None = None):
    """One cycle of right-preconditioned GMRES from x = 0 (Saad, Iterative Methods for Sparse
    Linear Systems, 2nd ed., Alg. 9.5, with modified Gram-Schmidt): K M^-1 y = b, x = M^-1 y.
    (x, iterations); x is None if ||b - K x|| <= rtol ||b|| (the true residual, checked) is not
    reached in `max_iterations`, or, from iteration `give_up_after` on, if the mean rate so far
    would not reach it by then."""
    b_norm = np.linalg.norm(b)
    if b_norm == 0.0:
        return np.zeros_like(b), 0
    m = max_iterations
    basis = np.empty((m + 1, b.size))
    z_basis = np.empty((m, b.size))
    hess = np.zeros((m + 1, m))
    basis[0] = b / b_norm
    target = rtol * b_norm
    for j in range(m):
        z_basis[j] = precondition(basis[j])
        w = k_times(z_basis[j])
        for i in range(j + 1):
            hess[i, j] = basis[i] @ w
            w -= hess[i, j] * basis[i]
        hess[j + 1, j] = np.linalg.norm(w)
        e1 = np.zeros(j + 2)
        e1[0] = b_norm
        y, *_ = np.linalg.lstsq(hess[: j + 2, : j + 1], e1, rcond=None)
        residual = np.linalg.norm(hess[: j + 2, : j + 1] @ y - e1)
        if residual <= target or hess[j + 1, j] <= 1e-300:
            x = y @ z_basis[: j + 1]
            return (x if np.linalg.norm(k_times(x) - b) <= target * 1.01 else None), j + 1
        if give_up_after is not None and j + 1 >= give_up_after and (residual / b_norm) ** (m / (j + 1)) > rtol:
            return None, j + 1
        basis[j + 1] = w / hess[j + 1, j]
    return None, m


def _symmetric_product(a):
    """v -> K v for the symmetric K whose upper triangle (CSR) is `a`, without building K
    (a^T is a CSC view): K v = a v + a^T v - diag(a) v.  On the hot path of every refined solve."""
    lower, diagonal = a.T, a.diagonal()
    return lambda v: a @ v + lower @ v - diagonal * v


def _symmetric_from_upper(a):
    """The full symmetric matrix whose upper triangle (CSR, as the symmetric solvers take it) is `a`."""
    return (a + a.T - sp.diags(a.diagonal())).tocsr()


def _checked(x: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(x)):
        raise LinearSolverError(f"{name} returned a non-finite solution (singular tangent?)")
    return x


AVAILABLE = ("pardiso", "pardiso-krylov", "pardiso-reuse", "pardiso-single", "pardiso-single-reuse",
             "pardiso-unsymmetric", "superlu")


def make_linear_solver(name: str = "pardiso"):
    """Solver by name; PARDISO falls back to SuperLU (with a warning) if MKL is missing."""
    if name not in AVAILABLE:
        raise ValueError(f"unknown linear solver {name!r}; choose one of {', '.join(AVAILABLE)}")
    if name.startswith("pardiso"):
        try:
            if name == "pardiso-krylov":
                return KrylovPardisoSolver()
            if name == "pardiso-single":
                return SinglePrecisionPardisoSolver()
            if name == "pardiso-single-reuse":
                return ReusedSinglePrecisionPardisoSolver()
            return PardisoSolver(symmetric=(name != "pardiso-unsymmetric"), reuse_factorization=(name == "pardiso-reuse"))
        except (ImportError, OSError) as exc:
            import warnings

            warnings.warn(f"PARDISO unavailable ({exc}); using SuperLU, which is much slower", RuntimeWarning)
            return SuperLUSolver()
    return SuperLUSolver()

