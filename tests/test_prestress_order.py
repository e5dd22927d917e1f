"""`topology.prestress_order`: the MTs and IFs present during the AF prestress (together) or
attached after it, stress-free in the prestressed state (actin_first)."""
import copy

import numpy as np
import pytest

from conftest import COARSE, REPO
from endopipe.job.prestress import displacement_in_tetrahedra, run_prestress


def test_displacement_in_tetrahedra_is_exact_for_an_affine_field():
    """Linear interpolation in the containing tetrahedron reproduces u = A x + b exactly, inside
    (barycentric weights) and, for a point outside every tetrahedron, by extrapolation."""
    rng = np.random.default_rng(3)
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], float)
    tets = np.array([[0, 1, 2, 3], [1, 2, 3, 4]])
    a, b = rng.normal(size=(3, 3)), rng.normal(size=3)
    u = x @ a.T + b
    pts = np.array([[0.1, 0.2, 0.3], [0.6, 0.5, 0.4], [0.9, 0.9, 0.9], [1.5, -0.2, 0.1]])
    got = displacement_in_tetrahedra({"points_um": x, "tets": tets}, u, pts)
    np.testing.assert_allclose(got, pts @ a.T + b, atol=1e-12)
    # a field that is affine only on the second tetrahedron: its interior points take it
    u2 = u.copy()
    u2[0] += 5.0
    np.testing.assert_allclose(displacement_in_tetrahedra({"points_um": x, "tets": tets}, u2, pts[1:3]),
                               pts[1:3] @ a.T + b, atol=1e-12)


@pytest.fixture(scope="module")
def sphere(coarse_sphere_frame):
    from endopipe.config import load_config
    from endopipe.job.model import load_mesh, load_topology

    cfg = load_config(REPO / "config" / "ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"]["prestress_increments"] = 2
    d = coarse_sphere_frame
    return cfg, load_mesh(d / "m.npz"), load_topology(d / "t.json")


def _prestressed(cfg, mesh, topology, order, drop=()):
    from endopipe.job.cases.sphere_supports import sphere_supports
    from endopipe.job.model import build_cell_model
    from endopipe.job.run import solver_options

    cfg = copy.deepcopy(cfg)
    cfg["topology"]["prestress_order"] = order
    topology = copy.deepcopy(topology)
    for fam in drop:
        del topology["families"][fam]
    model = build_cell_model("suspended", cfg, mesh, topology, "hybrid")
    options = solver_options(cfg, lambda msg: None, model)
    pre = run_prestress(model, cfg, cfg["cases"]["suspended"]["compression"], sphere_supports(model), options)
    assert pre.complete
    return model, pre


def _family_forces(model, state, family):
    es = model.families[family]
    fe, _ = es.evaluate(state, {"prestrain_scale": 1.0})
    return np.abs(fe).max()


def test_actin_first_leaves_mts_and_ifs_stress_free_and_the_cell_as_without_them(sphere):
    """actin_first: the prestressed mesh is the one of the same cell without MTs and IFs (they
    were not there), and the rebuilt MT and IF sets carry no force in it; together: the MTs help
    balance the prestress (compressed, non-zero forces) and the mesh differs."""
    cfg, mesh, topology = sphere
    n_mesh = len(mesh["points_um"])
    late, pre_late = _prestressed(cfg, mesh, topology, "actin_first")
    bare, pre_bare = _prestressed(cfg, mesh, topology, "together", drop=("MT", "IF"))
    together, pre_together = _prestressed(cfg, mesh, topology, "together")
    u_late, u_bare = pre_late.state.u_um[:n_mesh], pre_bare.state.u_um[:n_mesh]
    scale = np.abs(u_bare).max()
    assert scale > 0.1  # the prestress moves the cell (um)
    np.testing.assert_allclose(u_late, u_bare, atol=1e-6 * scale)
    for fam in ("MT", "IF"):
        assert _family_forces(late, pre_late.state, fam) < 1e-9
        assert late.families[fam] in late.element_sets
    assert _family_forces(together, pre_together.state, "MT") > 1.0  # pN
    assert np.abs(pre_together.state.u_um[:n_mesh] - u_bare).max() > 1e-4
    # the MT nodes were carried along with the cell: the centrosome moved with its tetrahedron
    centrosome = late.topology_node[topology["centrosome"]]
    assert np.linalg.norm(pre_late.state.u_um[centrosome]) > 1e-3
