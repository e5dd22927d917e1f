"""Knockout variants against closed forms: the force ratio to the hybrid, the element sets each
variant keeps, and the adherent model's actin cortex layer.

Units: um, pN, Pa (= pN/um^2); membrane stiffnesses mu t in pN/um.
"""
import copy
import json

import numpy as np
import pytest

from endopipe.config import load_config
from endopipe.fem.elements.membrane import MembraneElementSet
from endopipe.fem.elements.solid import SolidElementSet
from endopipe.fem.elements.truss import TrussElementSet
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions
from endopipe.job.run import write_status
from endopipe.results.collect import collect_summaries
from endopipe.fem.state import DofMap, State
from endopipe.names import VARIANTS

from conftest import COARSE, REPO, write_frame
from test_membrane import rect_tri3
from test_solid import box_tet4, uniaxial_stress_closed_form

# What each knockout removes (paper, Section 3.6), written out here rather than read from the
# package, so that a wrong table in the package is caught.
EXPECTED_REMOVED = {
    "hybrid": set(),
    "no_AF": {"AF", "AB"},
    "no_MT": {"MT"},
    "no_IF": {"IF"},
    "no_CSK": {"AF", "AB", "MT", "IF"},
}
CONTINUUM_AND_MEMBRANE = ("cytoplasm", "nucleus", "membrane")


@pytest.fixture(scope="module")
def ci_cfg():
    return load_config(REPO / "config" / "ci.yaml", COARSE)


@pytest.fixture(scope="module")
def frames(coarse_sphere_frame, ci_cfg, tmp_path_factory):
    """Coarse frames (topology + linear mesh) of the suspended (AF), adherent (AB) and flat cells."""
    root = tmp_path_factory.mktemp("knockout_frames")
    out = {"suspended": coarse_sphere_frame}
    for model in ("adherent", "flat"):
        out[model] = write_frame(model, ci_cfg, root / model)
    return out


# ---- 1. force_ratio_to_hybrid on a block with a cable in parallel ---------------------------

G_CYTO, K_CYTO = 170.0, 2770.0  # Pa, the cytoplasm's moduli
EA_CABLE = 500.0  # pN
LENGTHS = (2.0, 1.0, 1.0)  # block [0, 2] x [0, 1] x [0, 1] um


def uniaxial_nominal_stress(l, G=G_CYTO, K=K_CYTO):
    """Nominal stress P11 (Pa) of homogeneous uniaxial stress F = diag(l, m, m) of the
    neo-Hookean solid (the closed form of tests/test_solid.py)."""
    return uniaxial_stress_closed_form(l, G, K)[1]


def _block_reaction(l, with_cable):
    """Reaction (pN) on the face X = Lx moved to stretch l, the block on the symmetry planes
    X = 0, Y = 0, Z = 0 and (with_cable) a tension-only cable from (0, 0, 0) to (Lx, 0, 0)."""
    x, conn = box_tet4((2, 1, 1), LENGTHS)
    dm = DofMap(len(x), [])
    sets = [SolidElementSet("cytoplasm", conn, x, dm.solid_element_dofs(conn), G_CYTO, K_CYTO)]
    if with_cable:
        a = np.flatnonzero(np.all(np.isclose(x, [0.0, 0.0, 0.0]), axis=1))
        b = np.flatnonzero(np.all(np.isclose(x, [LENGTHS[0], 0.0, 0.0]), axis=1))
        cable = np.array([[a[0], b[0]]])
        sets.append(TrussElementSet("AF", cable, x, dm.solid_element_dofs(cable), EA_CABLE, 0.0, tension_only=True))
    sym = np.concatenate([3 * np.flatnonzero(np.isclose(x[:, ax], 0.0)) + ax for ax in range(3)])
    pulled = 3 * np.flatnonzero(np.isclose(x[:, 0], LENGTHS[0]))
    step = LoadStep("pull", dirichlet=[Dirichlet(sym, 0.0), Dirichlet(pulled, (l - 1.0) * LENGTHS[0])], n_increments=4)
    result = solve(sets, dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-10))
    return float(result.reaction(pulled).sum())


def _write_run(run_dir, model, case, variant, force_pN, deformation):
    """summary.json and status.json of a converged run, as run_job writes them."""
    run_dir.mkdir(parents=True)
    quantities = {"max_deformation": {"value": float(deformation), "unit": "1"},
                  "reaction_force_at_max": {"value": float(force_pN), "unit": "pN"}}
    summary = {"model": model, "case": case, "variant": variant, "endopipe_version": "test", "n_dofs": 0,
               "quantities": quantities}
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    write_status(run_dir, model, case, variant, "converged", wall_time_s=0.0, newton_iterations=1, n_dofs=0)
    return run_dir / "status.json"


def test_force_ratio_to_hybrid_of_a_block_and_a_cable_in_parallel(tmp_path):
    """Block (neo-Hookean, G = 170 Pa, K = 2770 Pa, cross-section A = 1 um^2) and a cable
    (EA = 500 pN, no prestrain, tension only) in parallel, both stretched to l:

        f_block = P11(l) A    (homogeneous uniaxial stress, `uniaxial_nominal_stress`)
        f_cable = EA max(l - 1, 0)
        force_ratio_to_hybrid(no cable) = f_block / (f_block + f_cable)

    i.e. l = 1.3 in "tension" (cable taut) and ratio 1 at l = 0.8 in "compression" (cable
    slack); the hybrid's own ratio is 1.  A run of another model without a hybrid gets no ratio.
    """
    area = LENGTHS[1] * LENGTHS[2]
    stretch = {"tension": 1.3, "compression": 0.8}
    expected, paths = {}, []
    for case, l in stretch.items():
        f_block = uniaxial_nominal_stress(l) * area
        f_cable = EA_CABLE * max(l - 1.0, 0.0)
        hybrid, no_cable = _block_reaction(l, True), _block_reaction(l, False)
        # the solved reactions are the closed forms (anchors the ratio below)
        assert no_cable == pytest.approx(f_block, rel=1e-8)
        assert hybrid == pytest.approx(f_block + f_cable, rel=1e-8)
        expected[(case, "no_AF")] = f_block / (f_block + f_cable)
        expected[(case, "hybrid")] = 1.0
        for variant, force in (("hybrid", hybrid), ("no_AF", no_cable)):
            paths.append(_write_run(tmp_path / "runs" / "block" / case / variant, "block", case, variant, force, l - 1.0))
    assert expected[("tension", "no_AF")] < 0.9  # the cable carries a real share of the force
    # a model with no hybrid run: no ratio for it
    paths.append(_write_run(tmp_path / "runs" / "lonely" / "tension" / "no_AF", "lonely", "tension", "no_AF", 42.0, 0.3))

    table = collect_summaries(paths, tmp_path / "summary.csv")
    ratios = table[table.quantity == "force_ratio_to_hybrid"]
    assert set(ratios["unit"]) == {"1"}
    got = {(r.case, r.variant): r.value for r in ratios[ratios.model == "block"].itertuples()}
    assert set(got) == set(expected)
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-8), key
    assert ratios[ratios.model == "lonely"].empty


# ---- 2. each variant removes exactly its families -------------------------------------------


def _topology_counts(topo: dict) -> dict:
    """Members per family, counted from the topology JSON: MT beam elements from the per-MT
    node chains (n_nodes - 1 each), truss families from their element lists, and both checked
    against the topology's own `counts` record."""
    fams = topo["families"]
    counts = {"MT": sum(len(m) - 1 for m in topo["microtubules"])}
    for fam in ("AF", "AB", "IF"):
        counts[fam] = len(fams[fam]["elements"]) if fam in fams else 0
    assert counts["MT"] == len(fams["MT"]["elements"]) == topo["counts"]["MT_elements"]
    for fam in ("AF", "AB", "IF"):
        assert counts[fam] == topo["counts"][fam], fam
    return counts


@pytest.mark.parametrize("model,actin", [("suspended", "AF"), ("adherent", "AB")])
def test_each_variant_removes_exactly_its_families(frames, ci_cfg, model, actin):
    """Variant v keeps the sets cytoplasm, nucleus, membrane (always, identical) and every
    family f of the topology with members and f not in removed(v); each kept family's set has
    as many elements as the topology has members of f, on the topology's own node positions.
    Nodes: n = n_mesh + (topology nodes off the mesh used by a kept family); MT nodes rotate."""
    assert set(VARIANTS) == set(EXPECTED_REMOVED)
    d = frames[model]
    mesh, topo = load_mesh(d / "m.npz"), load_topology(d / "t.json")
    counts = _topology_counts(topo)
    assert counts[actin] > 0 and counts["MT"] > 0 and counts["IF"] > 0
    region = np.asarray(mesh["tet_region"])
    continuum_counts = {"cytoplasm": int((region == 1).sum()), "nucleus": int((region == 2).sum()),
                        "membrane": len(mesh["surface_tris"])}
    coords = np.asarray(topo["nodes"]["coordinates_um"], float)
    off_mesh = np.asarray(mesh["anchor_nodes"]) < 0
    n_mesh = len(mesh["points_um"])
    reference = build_cell_model(model, ci_cfg, mesh, topo, "hybrid")
    ref_sets = {es.name: es for es in reference.element_sets}
    for variant in VARIANTS:
        cm = build_cell_model(model, ci_cfg, mesh, topo, variant)
        kept = {f for f, n in counts.items() if n > 0 and f not in EXPECTED_REMOVED[variant]}
        names = [es.name for es in cm.element_sets]
        assert len(names) == len(set(names)), names
        assert set(names) == set(CONTINUUM_AND_MEMBRANE) | kept, variant
        assert set(cm.families) == kept, variant
        sets = {es.name: es for es in cm.element_sets}
        for name in CONTINUUM_AND_MEMBRANE:  # always present, identical to the hybrid's
            assert len(sets[name].conn) == continuum_counts[name]
            np.testing.assert_array_equal(sets[name].conn, ref_sets[name].conn)
            np.testing.assert_array_equal(sets[name].dofs, ref_sets[name].dofs)
        np.testing.assert_array_equal(sets["membrane"].layers, ref_sets["membrane"].layers)
        np.testing.assert_array_equal(cm.state0.x0_um[:n_mesh], np.asarray(mesh["points_um"], float))
        used = np.zeros(len(coords), bool)
        for fam in kept:
            es = sets[fam]
            assert es is cm.families[fam]
            assert len(es.conn) == len(es.dofs) == counts[fam], (variant, fam)
            members = np.asarray(topo["families"][fam]["elements"], dtype=np.int64)
            np.testing.assert_allclose(cm.state0.x0_um[es.conn], coords[members], atol=1e-6)
            used[members.ravel()] = True
        assert cm.dofmap.n_nodes == n_mesh + int((off_mesh & used).sum()), variant
        if "MT" in kept:
            mt_nodes = np.unique(np.asarray(topo["families"]["MT"]["elements"]).ravel())
            assert cm.dofmap.n_rot == mt_nodes.size
        else:
            assert cm.dofmap.n_rot == 0


# ---- 3. the adherent model's actin cortex layer ---------------------------------------------


def _patch_forces(layers, F):
    """Nodal forces on a flat 2 x 1.5 um tri3 patch under the homogeneous in-plane F (3 x 3)."""
    x, conn = rect_tri3(4, 3, 2.0, 1.5)
    dm = DofMap(len(x), [])
    es = MembraneElementSet("membrane", conn, x, dm.solid_element_dofs(conn), layers, wrinkling=True)
    st = State.initial(x, 0)
    st.u_um[:] = x @ F.T - x
    f = np.zeros(dm.n_dofs)
    np.add.at(f, es.dofs, es.evaluate(st)[0])
    return x, f.reshape(-1, 3)


@pytest.mark.parametrize("mode,l", [("equibiaxial", 1.1), ("uniaxial", 1.3)])
def test_cortex_adds_its_in_plane_stiffness(ci_cfg, mode, l):
    """Layered incompressible neo-Hookean membrane, mu_t = sum_i G_i t_i (membrane + cortex):

        equibiaxial x = l X, y = l Y:  edge force on X = Lx = mu_t (1 - l^-6) l Ly
        uniaxial x = l X, y = l^-1/2 Y (free width):  edge force on X = Lx = mu_t (l - l^-2) Ly

    so membrane + cortex against the membrane alone is (G_m t_m + G_c t_c) / (G_m t_m)."""
    mat = ci_cfg["materials"]
    cm = (mat["membrane"]["shear_modulus_Pa"], mat["membrane"]["thickness_um"])
    ac = (mat["cortex"]["shear_modulus_Pa"], mat["cortex"]["thickness_um"])
    F = np.diag([l, l, 1.0]) if mode == "equibiaxial" else np.diag([l, l**-0.5, 1.0])
    per_width = (1.0 - l**-6) * l if mode == "equibiaxial" else l - l**-2
    Ly = 1.5
    forces = {}
    for key, layers in (("membrane", [cm]), ("membrane+cortex", [cm, ac])):
        x, f = _patch_forces(layers, F)
        forces[key] = f[np.isclose(x[:, 0], 2.0), 0].sum()
        mu_t = sum(G * t for G, t in layers)
        assert forces[key] == pytest.approx(mu_t * per_width * Ly, rel=1e-12), key
    assert forces["membrane+cortex"] / forces["membrane"] == pytest.approx((cm[0] * cm[1] + ac[0] * ac[1]) / (cm[0] * cm[1]), rel=1e-12)


def _triangle_area_um2(points, tris):
    p = np.asarray(points, float)[tris[:, :3]]
    return float(0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum())


@pytest.mark.parametrize("cortex", [None, (500.0, 0.3)], ids=["config", "altered_config"])
def test_adherent_model_carries_the_cortex_layer(frames, ci_cfg, cortex):
    """The built models' membrane set under the uniform dilation x = c + l (X - c) (every point
    stretched l in every tangent direction, closed surface of reference area A0):

        energy = A0 mu_t / 2 (2 l^2 + l^-4 - 3),
        mu_t = G_m t_m + G_c t_c on the adherent model (every variant), G_m t_m on the others,

    with G, t the config's values (also for a config with other cortex values)."""
    cfg = copy.deepcopy(ci_cfg)
    if cortex is not None:
        cfg["materials"]["cortex"].update(shear_modulus_Pa=cortex[0], thickness_um=cortex[1])
    mat = cfg["materials"]
    membrane = (mat["membrane"]["shear_modulus_Pa"], mat["membrane"]["thickness_um"])
    ac = (mat["cortex"]["shear_modulus_Pa"], mat["cortex"]["thickness_um"])
    l = 1.2
    for model, d in frames.items():
        mesh, topo = load_mesh(d / "m.npz"), load_topology(d / "t.json")
        layers = [membrane, ac] if model == "adherent" else [membrane]
        mu_t = sum(G * t for G, t in layers)
        for variant in (VARIANTS if model == "adherent" else ("hybrid",)):
            cm = build_cell_model(model, cfg, mesh, topo, variant)
            sets = {s.name: s for s in cm.element_sets}
            assert "membrane" in sets, (model, variant)
            es = sets["membrane"]
            x0 = cm.state0.x0_um
            st = State.initial(x0, cm.dofmap.n_rot)
            st.u_um[:] = (l - 1.0) * (x0 - x0.mean(axis=0))
            area = _triangle_area_um2(x0, es.conn)
            assert es.energy(st) == pytest.approx(area * mu_t / 2 * (2 * l**2 + l**-4 - 3), rel=1e-10), (model, variant)
            np.testing.assert_array_equal(es.layers, np.array(layers, float))


@pytest.mark.parametrize("model,actin", [("suspended", "AF"), ("adherent", "AB")])
def test_filaments_take_their_sections_from_the_config(frames, ci_cfg, model, actin):
    """The topology JSON holds no materials: the filament sets take E, d, nu and eps0 from the
    config's materials, so other materials on the same frame give other EA, EI and prestrain.
    The families of `CellModel.topology` carry the same sections as `CellModel.sections`."""
    d = frames[model]
    mesh, topo = load_mesh(d / "m.npz"), load_topology(d / "t.json")
    assert not any("section" in fam for fam in topo["families"].values())
    cfg = copy.deepcopy(ci_cfg)
    section = {"AF": "actin_filament", "AB": "actin_bundle"}[actin]
    cfg["materials"][section].update(youngs_modulus_Pa=1.5e9, diameter_um=0.006, prestrain=-0.1)
    cfg["materials"]["intermediate_filament"]["prestrain"] = 0.3
    cfg["materials"]["microtubule"].update(youngs_modulus_Pa=2.0e9, outer_diameter_um=0.03, inner_diameter_um=0.0)
    cm = build_cell_model(model, cfg, mesh, topo, "hybrid")
    truss = cm.families[actin]
    np.testing.assert_array_equal(truss.EA_pN, 1.5e9 * (np.pi * 0.006 * 0.006 / 4.0))
    np.testing.assert_array_equal(truss.prestrain, -0.1)
    np.testing.assert_array_equal(cm.families["IF"].prestrain, 0.3)
    np.testing.assert_array_equal(cm.families["MT"].EI_pN_um2, 2.0e9 * (np.pi * 0.03**4 / 64.0))
    assert set(cm.sections) == set(cm.families)
    assert all("section" not in spec for spec in cm.topology["families"].values())  # geometry only
    assert cm.sections[actin]["EA_pN"] == 1.5e9 * (np.pi * 0.006 * 0.006 / 4.0)
    base = build_cell_model(model, ci_cfg, mesh, topo, "hybrid")
    assert base.families[actin].EA_pN[0] != truss.EA_pN[0]
