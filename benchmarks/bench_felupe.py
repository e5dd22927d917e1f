"""Benchmark: endopipe against felupe on the same continuum sphere compression.

The problem of `bench_sphere_compression.py`: cytoplasm + nucleus, quadratic tetrahedra
(the same gmsh nodes and tet10 cells from `endopipe.frame.mesh.build_mesh`, VTK node order, which
is felupe's too), the same 4-point quadrature, frictionless rigid plates moving from the
poles to +-D/4, the same in-plane supports.  Material: felupe's `NeoHooke(mu, bulk)` is
W = mu/2 (J^(-2/3) tr C - 3) + bulk/2 (J - 1)^2, the strain energy of
`endopipe.fem.materials.NeoHookean` term by term (G = mu, K = bulk); this is checked numerically
below (energy, stress and tangent at a random F).

endopipe runs first with its adaptive increments; felupe is then given exactly the load
fractions endopipe took.  felupe solves with PARDISO through pypardiso, real symmetric
indefinite (mtype -2, as endopipe) on the upper triangle of its reduced tangent, the
analysis reused while the reduced pattern does not change.  Two contact treatments for felupe:

- "active-set" (default): the same frictionless contact as endopipe -- an active set of
  outer-surface nodes whose z displacement is prescribed to follow the plate (felupe
  Dirichlet dofs), released when the plate would pull; felupe's `newtonraphson` solves each
  pass, passes repeat until the set settles (endopipe's strict anti-cycling rules,
  `contact_releases_per_increment: 0`: a node activated in an increment is not released in
  it, a released node comes back only if it penetrates by more than 1e-4 um).  endopipe's
  default since allows one such release, so against this emulation its forces differ by the
  nodes the strict rule leaves pulling (about 1% mid-range); the penalty run is the
  independent check.
- "penalty": felupe's own `ContactRigidPlane` (frictionless penalty; penalty stiffness
  `--penalty-multiplier` x the mean normal nodal stiffness of the candidate nodes) with a centre point per plate moved by a felupe `Boundary`, run by
  `felupe.Step`; the penalty lets nodes penetrate slightly, so forces differ a little.

Reported: setup and solve wall time and the CPU time of each code (the ratio is taken on CPU
time, which other jobs on a shared machine disturb less than wall time), Newton iterations, the plates' contact
nodes (and how many of them pull, i.e. carry a tensile reaction, and with what force), the time ratio
endopipe/felupe (goal <= 0.5), and the two plate-force curves side by side with their largest
relative difference (goal within 1%).  Single-threaded BLAS/MKL, one process, one after the
other.

endopipe runs once per `--linear-solvers` entry (default: pardiso-single, the default solver,
then pardiso, double precision throughout); each is compared with each felupe run.  Both codes
on two cores: `MKL_NUM_THREADS=2 OMP_NUM_THREADS=2 python benchmarks/bench_felupe.py`.

    python benchmarks/bench_felupe.py [--size-factor 1.0] [--contact both|active-set|penalty]
                                      [--linear-solvers pardiso-single pardiso pardiso-krylov]
                                      [--endopipe-contact active_set|penalty|augmented_lagrangian]
                                      [--endopipe-predictor none|secant] [--endopipe-linear-forcing ETA]
                                      [--fixed-increments N]
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("FELUPE_VERBOSE", "false")

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_sphere_compression import sphere_compression_problem  # noqa: E402

from endopipe.config import load_config  # noqa: E402
from endopipe.fem.contact import plane_force  # noqa: E402
from endopipe.fem.elements.solid import SolidElementSet  # noqa: E402
from endopipe.fem.linsolve import AVAILABLE  # noqa: E402
from endopipe.fem.materials import NeoHookean  # noqa: E402
from endopipe.fem.newton import solve  # noqa: E402
from endopipe.fem.steps import CONTACT_FORMULATIONS, PREDICTORS, SolverOptions  # noqa: E402

GOAL_TIME_RATIO = 0.5
GOAL_FORCE_DIFFERENCE = 0.01
FELUPE_TOL = 1e-6  # felupe: |r_free| / |r_prescribed| (endopipe: rtol 1e-6 and a correction criterion)
CONTACT_TOL_UM = 1e-9  # as endopipe's SolverOptions.contact_tol_um
REACTIVATION_UM = 1e-4  # as endopipe's SolverOptions.contact_reactivation_um


class SymmetricPardiso:
    """felupe `solver(A, b)`: MKL PARDISO mtype -2 on triu(A); analysis kept per pattern."""

    def __init__(self):
        import pypardiso

        self.pardiso = pypardiso.PyPardisoSolver(mtype=-2)
        self.pattern = None
        self.time_s = 0.0
        self.calls = 0
        self.analyses = 0

    def __call__(self, A, b):
        t0 = time.perf_counter()
        upper = sp.triu(A, format="csr")
        upper.sort_indices()
        if not np.all(np.isfinite(upper.data)):  # MKL would crash on NaN
            import felupe as fem

            raise fem.NewtonConvergenceError("non-finite tangent")
        s = self.pardiso
        s._check_A(upper)
        rhs = np.asfortranarray(np.asarray(b, dtype=np.float64).reshape(-1, 1))
        same = (self.pattern is not None and self.pattern[0].shape == upper.indptr.shape
                and self.pattern[1].shape == upper.indices.shape
                and np.array_equal(self.pattern[0], upper.indptr) and np.array_equal(self.pattern[1], upper.indices))
        if not same:
            if self.pattern is not None:
                s.free_memory(everything=True)
            s.set_phase(11)
            s._call_pardiso(upper, rhs)
            self.pattern = (upper.indptr.copy(), upper.indices.copy())
            self.analyses += 1
        s.set_phase(23)
        x = s._call_pardiso(upper, rhs).ravel()
        self.time_s += time.perf_counter() - t0
        self.calls += 1
        return x

    def free(self):
        if self.pattern is not None:
            self.pardiso.free_memory(everything=True)
            self.pattern = None


def check_same_material(G_Pa: float, K_Pa: float):
    """Largest relative difference of energy, stress, tangent between felupe and endopipe."""
    import felupe as fem

    rng = np.random.default_rng(0)
    F = np.eye(3) + 0.3 * rng.standard_normal((3, 3))
    if np.linalg.det(F) <= 0:
        F[:, 0] *= -1
    ours = NeoHookean(G_Pa, K_Pa)
    theirs = fem.NeoHooke(mu=G_Pa, bulk=K_Pa)
    Ff = F.reshape(3, 3, 1, 1)
    W = theirs.function([Ff, None])[0].ravel()[0]
    P = theirs.gradient([Ff, np.zeros(0)])[0][..., 0, 0]
    A = theirs.hessian([Ff, np.zeros(0)])[0][..., 0, 0]
    P0, A0 = ours.stress_and_tangent(F)
    W0 = ours.energy_density(F)
    return max(abs(W - W0) / abs(W0), np.abs(P - P0).max() / np.abs(P0).max(), np.abs(A - A0).max() / np.abs(A0).max())


def _contact_nodes(planes, active, residual):
    """Number of contact nodes on both plates and their normal reactions (< 0: the plate pulls)."""
    normal = []
    for p in planes:
        nodes = np.array(sorted(active[p.name]), dtype=np.int64)
        normal.append(p.side * residual[3 * nodes + 2])
    normal = np.concatenate(normal)
    return normal.size, normal


# ------------------------------------------------------------------------------ endopipe
def run_endopipe(cfg, mesh, steps, planes, dm, st, linear_solver="pardiso", contact="active_set",
                 penalty_factor=100.0, predictor="none", linear_forcing=0.0, growth=None):
    t0, c0 = time.perf_counter(), time.process_time()
    x0 = mesh.points_um
    sets = []
    for rid, part in ((1, "cytoplasm"), (2, "nucleus")):
        conn = mesh.tets[mesh.tet_region == rid]
        m = cfg["materials"][part]
        sets.append(SolidElementSet(part, conn, x0, dm.solid_element_dofs(conn), m["shear_modulus_Pa"],
                                    m["bulk_modulus_Pa"]))
    t_setup, c_setup = time.perf_counter() - t0, time.process_time() - c0
    curve = []

    def record(rec, state, res):
        n_act, pull = _contact_nodes(planes, {p.name: res.contact_active[p.name] for p in planes}, res.residual)
        curve.append((rec["load_fraction"], plane_force(res, planes[0])[2], plane_force(res, planes[1])[2],
                      rec["iterations"], rec["active_set_passes"], n_act, int((pull < 0).sum()), pull[pull < 0].sum()))

    t0, c0 = time.perf_counter(), time.process_time()
    options = SolverOptions(linear_solver=linear_solver, contact=contact, contact_penalty_factor=penalty_factor,
                            predictor=predictor, linear_forcing=linear_forcing,
                            growth=SolverOptions().growth if growth is None else growth)
    res = solve(sets, dm, st, steps, options, on_increment=record)
    t_solve, c_solve = time.perf_counter() - t0, time.process_time() - c0
    return {"setup_s": t_setup, "solve_s": t_solve, "cpu_s": c_setup + c_solve, "curve": np.array(curve),
            "timing": res.timing,
            "iterations": int(sum(r["iterations"] for r in res.increments))}


# ------------------------------------------------------------------------------ felupe
def _felupe_model(cfg, mesh, extra_points=None):
    """Meshes, regions, fields and solid bodies; all meshes share one point array."""
    import felupe as fem

    points = mesh.points_um if extra_points is None else np.vstack([mesh.points_um, extra_points])
    m_all = fem.Mesh(points, mesh.tets, "tetra10")
    # the container only numbers the dofs: no gradients needed
    r_all = fem.Region(m_all, fem.QuadraticTetra(), fem.TetrahedronQuadrature(order=2), grad=False)
    field = fem.FieldContainer([fem.Field(r_all, dim=3)])
    solids = []
    for rid, part in ((1, "cytoplasm"), (2, "nucleus")):
        m = cfg["materials"][part]
        sub = fem.Mesh(points, mesh.tets[mesh.tet_region == rid], "tetra10")
        region = fem.RegionQuadraticTetra(sub)  # 4-point rule, as endopipe's degree 2
        sub_field = fem.FieldContainer([fem.Field(region, dim=3)])
        sub_field.link(field)
        solids.append(fem.SolidBody(fem.NeoHooke(mu=m["shear_modulus_Pa"], bulk=m["bulk_modulus_Pa"]), sub_field))
    return m_all, field, solids


def _support_boundaries(field, n_points, support_nodes):
    import felupe as fem

    c, a, b = support_nodes
    def mask(node):
        out = np.zeros(n_points, dtype=bool)
        out[node] = True
        return out
    return {
        "centre_xy": fem.Boundary(field[0], mask=mask(c), skip=(0, 0, 1)),
        "equator_y": fem.Boundary(field[0], mask=mask(a), skip=(1, 0, 1)),
        "pole_xy": fem.Boundary(field[0], mask=mask(b), skip=(0, 0, 1)),
    }


def run_felupe_active_set(cfg, mesh, planes, support_nodes, lams, max_passes=30):
    """Same contact as endopipe: active set with prescribed z, felupe Newton per pass."""
    import felupe as fem

    t0, c0 = time.perf_counter(), time.process_time()
    m_all, field, solids = _felupe_model(cfg, mesh)
    n = m_all.npoints
    x0 = mesh.points_um
    supports = _support_boundaries(field, n, support_nodes)
    dof0_support, _ = fem.dof.partition(field, supports)
    t_setup, c_setup = time.perf_counter() - t0, time.process_time() - c0

    solver = SymmetricPardiso()
    active = {p.name: set() for p in planes}
    for p in planes:  # nodes touching a plate at the start are in contact from the first solve
        gap = p.side * (x0[p.nodes, 2] - p.position(0.0))
        active[p.name].update(int(k) for k in p.nodes[gap <= CONTACT_TOL_UM])
    curve, iterations = [], 0
    t0, c0 = time.perf_counter(), time.process_time()
    for lam in lams:
        pos = {p.name: p.position(lam) for p in planes}
        history = {}
        # predictor: nodes the moved plates overlap at the last converged state start active
        # (endopipe activates penetrating nodes after each Newton iteration instead, which a
        # felupe Newton run cannot); they may be released by the passes
        x = x0 + field[0].values
        for p in planes:
            gap = p.side * (x[p.nodes, 2] - pos[p.name])
            active[p.name].update(int(k) for k in p.nodes[gap < -CONTACT_TOL_UM])
        for n_pass in range(max_passes):
            z_dofs, z_vals = [], []
            for p in planes:
                nodes = np.array(sorted(active[p.name]), dtype=np.int64)
                z_dofs.append(3 * nodes + 2)
                z_vals.append(pos[p.name] - x0[nodes, 2])
            z_dofs, z_vals = np.concatenate(z_dofs), np.concatenate(z_vals)
            dof0 = np.concatenate([dof0_support, z_dofs])
            order = np.argsort(dof0)
            dof0 = dof0[order]
            ext0 = np.concatenate([np.zeros(dof0_support.size), z_vals])[order]
            free = np.ones(3 * n, dtype=bool)
            free[dof0] = False
            dof1 = np.flatnonzero(free)
            res = fem.newtonraphson(items=solids, x0=field, dof0=dof0, dof1=dof1, ext0=ext0, solver=solver,
                                    tol=FELUPE_TOL, verbose=0, plugins=[fem.LinesearchPlugin(residual=False)])
            field.link(res.x)
            iterations += res.iterations
            r = res.fun
            x = x0 + field[0].values
            changed = False
            scale = 1e-6 + 1e-9 * np.abs(r).max()
            for p in planes:
                act = active[p.name]
                gap = p.side * (x[p.nodes, 2] - pos[p.name])
                for k, g in zip(p.nodes[gap < -CONTACT_TOL_UM], gap[gap < -CONTACT_TOL_UM]):
                    k = int(k)
                    if k in act or (history.get((p.name, k)) == "released" and g > -REACTIVATION_UM):
                        continue
                    act.add(k)
                    history[(p.name, k)] = "activated"
                    changed = True
                for k in list(act):
                    if history.get((p.name, k)) == "activated":
                        continue
                    if p.side * r[3 * k + 2] < -scale:  # the plate would pull the node
                        act.discard(k)
                        history[(p.name, k)] = "released"
                        changed = True
            if not changed:
                break
        else:
            raise RuntimeError(f"felupe active set did not settle at load fraction {lam}")
        forces = [r[3 * np.array(sorted(active[p.name]), dtype=np.int64) + 2].sum() for p in planes]
        n_act, pull = _contact_nodes(planes, active, r)
        curve.append((lam, forces[0], forces[1], iterations, n_pass + 1, n_act, int((pull < 0).sum()),
                      pull[pull < 0].sum()))
    t_solve, c_solve = time.perf_counter() - t0, time.process_time() - c0
    solver.free()
    return {"setup_s": t_setup, "solve_s": t_solve, "cpu_s": c_setup + c_solve, "curve": np.array(curve),
            "iterations": iterations,
            "linear_solve_s": solver.time_s, "linear_solves": solver.calls, "analyses": solver.analyses}


def run_felupe_penalty(cfg, mesh, planes, support_nodes, lams, multiplier):
    """felupe's own frictionless rigid-plane contact (penalty), run by felupe.Step."""
    import felupe as fem

    t0, c0 = time.perf_counter(), time.process_time()
    centres = np.array([[0.0, 0.0, p.start_um] for p in planes])
    m_all, field, solids = _felupe_model(cfg, mesh, extra_points=centres)
    n = m_all.npoints
    centre_ids = [n - 2, n - 1]
    # penalty stiffness: `multiplier` x the mean normal (zz) diagonal stiffness of the candidate
    # nodes at the reference state -- felupe's own `items=` scaling, evaluated once here because
    # `items=` would re-link each body to the contact's container field (one body per field)
    diag = sum(solid.assemble.matrix().diagonal() for solid in solids)
    contacts = []
    for p, cid in zip(planes, centre_ids):
        stiffness_pN_per_um = multiplier * diag[3 * p.nodes + 2].mean()
        contacts.append(fem.ContactRigidPlane(field, points=p.nodes, centerpoint=cid, normal=[0.0, 0.0, float(p.side)],
                                              friction=0.0, multiplier=stiffness_pN_per_um))
    boundaries = _support_boundaries(field, n, support_nodes)
    ramp = {}
    for p, cid in zip(planes, centre_ids):
        mask = np.zeros(n, dtype=bool)
        mask[cid] = True
        boundaries[p.name + "_xy"] = fem.Boundary(field[0], mask=mask, skip=(0, 0, 1))
        boundaries[p.name + "_z"] = fem.Boundary(field[0], mask=mask, skip=(1, 1, 0))
        ramp[boundaries[p.name + "_z"]] = (p.end_um - p.start_um) * np.asarray(lams)
    step = fem.Step(items=[*solids, *contacts], ramp=ramp, boundaries=boundaries)
    t_setup, c_setup = time.perf_counter() - t0, time.process_time() - c0

    solver = SymmetricPardiso()
    curve, iterations = [], 0
    t0, c0 = time.perf_counter(), time.process_time()
    for lam, res in zip(lams, step.generate(x0=field, solver=solver, tol=FELUPE_TOL, verbose=0,
                                                        plugins=[fem.LinesearchPlugin(residual=False)])):
        iterations += res.iterations
        # reaction of a centre point = force of the plate on the body (endopipe's sign)
        forces = [res.fun[3 * cid + 2] for cid in centre_ids]
        n_act = sum(int(np.sum(c.results.active)) for c in contacts)
        curve.append((lam, forces[0], forces[1], iterations, 1, n_act, 0, 0.0))
    t_solve, c_solve = time.perf_counter() - t0, time.process_time() - c0
    solver.free()
    if len(curve) != len(lams):
        raise RuntimeError(f"felupe penalty run stopped after {len(curve)} of {len(lams)} increments")
    return {"setup_s": t_setup, "solve_s": t_solve, "cpu_s": c_setup + c_solve, "curve": np.array(curve),
            "iterations": iterations,
            "linear_solve_s": solver.time_s, "linear_solves": solver.calls, "analyses": solver.analyses}


def report(name, ours, theirs):
    t_ours = ours["setup_s"] + ours["solve_s"]
    t_theirs = theirs["setup_s"] + theirs["solve_s"]
    co, ct = ours["curve"], theirs["curve"]
    print(f"\n--- endopipe vs felupe ({name}) ---")
    print(f"{'plate travel':>12s} {'endopipe top pN':>16s} {'felupe top pN':>14s} {'rel. diff':>10s} "
          f"{'endopipe |bottom|':>18s} {'felupe |bottom|':>16s}   contact nodes, both plates (pulling, their pN): endopipe | felupe")
    rel = []
    for (lam, fo, bo, _, _, no, po, so), (_, ft, bt, _, _, nt, pt, st) in zip(co, ct):
        d = abs(ft - fo) / abs(fo)
        rel.append(d)
        print(f"{lam:12.4f} {fo:16.3f} {ft:14.3f} {d:10.2e} {abs(bo):18.3f} {abs(bt):16.3f}   "
              f"{int(no):4d} ({int(po)}, {so:.1f}) | {int(nt):4d} ({int(pt)}, {st:.1f})")
    rel_max = max(rel)
    print(f"max relative difference of the top plate force from the second increment on: {max(rel[1:]):.2e}"
          if len(rel) > 1 else "")
    ratio_wall = t_ours / t_theirs
    ratio = ours["cpu_s"] / theirs["cpu_s"]
    print(f"endopipe: setup {ours['setup_s']:.2f} s + solve {ours['solve_s']:.1f} s = {t_ours:.1f} s wall "
          f"({ours['cpu_s']:.1f} s CPU), {ours['iterations']} Newton iterations ({ours['solve_s'] / ours['iterations']:.3f} s "
          f"each; linear solves {ours['timing']['linear_solve_s']:.1f} s, assembly {ours['timing']['assembly_s']:.1f} s)")
    print(f"felupe:   setup {theirs['setup_s']:.2f} s + solve {theirs['solve_s']:.1f} s = {t_theirs:.1f} s wall "
          f"({theirs['cpu_s']:.1f} s CPU), {theirs['iterations']} Newton iterations "
          f"({theirs['solve_s'] / theirs['iterations']:.3f} s each; linear solves {theirs['linear_solve_s']:.1f} s in "
          f"{theirs['linear_solves']} calls, {theirs['analyses']} PARDISO analyses)")
    per_it = (ours["cpu_s"] / ours["iterations"]) / (theirs["cpu_s"] / theirs["iterations"])
    print(f"RESULT [{name}] time endopipe/felupe (CPU) = {ours['cpu_s']:.1f} / {theirs['cpu_s']:.1f} s = {ratio:.2f} "
          f"(goal <= {GOAL_TIME_RATIO}: {'met' if ratio <= GOAL_TIME_RATIO else 'NOT met'}); wall {ratio_wall:.2f}; "
          f"per iteration (CPU) {per_it:.2f}; iterations {ours['iterations']} / {theirs['iterations']}")
    print(f"RESULT [{name}] max relative difference of the top plate force = {rel_max:.2e} (goal <= "
          f"{GOAL_FORCE_DIFFERENCE:g}: {'met' if rel_max <= GOAL_FORCE_DIFFERENCE else 'NOT met'})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--size-factor", type=float, default=1.0)
    ap.add_argument("--contact", default="both", choices=("active-set", "penalty", "both"))
    ap.add_argument("--linear-solvers", nargs="+", default=["pardiso-single", "pardiso"], choices=AVAILABLE,
                    help="endopipe's linear solvers to time (felupe gets the load fractions of the first)")
    ap.add_argument("--penalty-multiplier", type=float, default=100.0,
                    help="felupe ContactRigidPlane multiplier (x the mean nodal stiffness); endopipe's "
                         "contact_penalty_factor too")
    ap.add_argument("--endopipe-contact", default="active_set", choices=CONTACT_FORMULATIONS,
                    help="endopipe's frictionless plates (SolverOptions.contact); penalty: the same penalty as "
                         "felupe's (multiplier x the candidates' mean normal diagonal stiffness)")
    ap.add_argument("--endopipe-predictor", default="none", choices=PREDICTORS,
                    help="endopipe's first iterate of an increment (SolverOptions.predictor)")
    ap.add_argument("--endopipe-linear-forcing", type=float, default=None,
                    help="endopipe's inexact Newton (SolverOptions.linear_forcing); default: the config's "
                         "solver.linear_forcing")
    ap.add_argument("--fixed-increments", type=int, metavar="N",
                    help="endopipe in N equal increments, none grown (felupe then gets the same load fractions)")
    args = ap.parse_args(argv)
    import felupe

    cfg = load_config(args.config)
    if args.endopipe_linear_forcing is None:
        args.endopipe_linear_forcing = float(cfg["solver"]["linear_forcing"])
    mesh, dm, st, _, steps, planes, support_nodes, t_mesh = sphere_compression_problem(cfg, args.size_factor, 2)
    if args.fixed_increments:
        steps[0].n_increments = args.fixed_increments
        steps[0].max_increment = 1.0 / args.fixed_increments
    print(f"continuum sphere: {len(mesh.tets)} tet10, {dm.n_dofs} DOFs (size_factor {args.size_factor}), meshing "
          f"{t_mesh:.1f} s; felupe {felupe.__version__}")
    for part in ("cytoplasm", "nucleus"):
        m = cfg["materials"][part]
        d = check_same_material(m["shear_modulus_Pa"], m["bulk_modulus_Pa"])
        print(f"material {part}: felupe NeoHooke vs endopipe NeoHookean, largest relative difference of W, P, A "
              f"at a random F: {d:.1e}")
    ours_by_solver = {}
    for linear_solver in args.linear_solvers:
        ours = run_endopipe(cfg, mesh, steps, planes, dm, st, linear_solver, args.endopipe_contact,
                            args.penalty_multiplier, args.endopipe_predictor, args.endopipe_linear_forcing,
                            1.0 if args.fixed_increments else None)
        ours_by_solver[linear_solver] = ours
        print(f"endopipe ({linear_solver}, contact {args.endopipe_contact}, "
              f"{ours['timing']['factorisations']} factorisations): "
              f"{len(ours['curve'])} increments ({ours['iterations']} iterations), {ours['solve_s']:.1f} s "
              f"({ours['cpu_s']:.1f} s CPU); load fractions {', '.join(f'{v:.4f}' for v in ours['curve'][:, 0])}",
              flush=True)
    lams = list(ours_by_solver[args.linear_solvers[0]]["curve"][:, 0])
    for linear_solver, ours in ours_by_solver.items():
        if list(ours["curve"][:, 0]) != lams:
            print(f"note: endopipe with {linear_solver} took other load fractions than with "
                  f"{args.linear_solvers[0]}; its forces are compared increment by increment all the same")
    runs = {"active-set": lambda: run_felupe_active_set(cfg, mesh, planes, support_nodes, lams),
            "penalty": lambda: run_felupe_penalty(cfg, mesh, planes, support_nodes, lams, args.penalty_multiplier)}
    names = ["active-set", "penalty"] if args.contact == "both" else [args.contact]
    for name in names:
        theirs = runs[name]()
        for linear_solver, ours in ours_by_solver.items():
            report(f"{name} contact; endopipe {linear_solver}", ours, theirs)
    print(f"peak memory (RSS) of the process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
