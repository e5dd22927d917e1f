"""The biaxial load case (the paper's discussion: "biaxial tension (in circumferential and axial
directions) should be preferred in the future"): a closed form of homogeneous equibiaxial
stretch, and the case itself on the CI flat mesh.  Units: um, pN, Pa (= pN/um^2).

Closed form.  A compressible neo-Hookean block, W = G/2 (I1bar - 3) + K/2 (J - 1)^2
(`endopipe.fem.materials.NeoHookean`), stretched equibiaxially in plane with its top free:
F = diag(l, l, m), J = l^2 m, I1 = 2 l^2 + m^2, P = a F + b F^-T with a = G J^(-2/3) and
b = K J (J - 1) - a I1 / 3.  The free top gives P33 = a m + b / m = 0 for m (brentq), then
P11 = a l + b / l, the Cauchy stress sigma_xx = P11 l / J, and the edge force per unit current
length sigma_xx m H (H the undeformed thickness); the total force on the face x = L is
P11 L H (nominal stress times the undeformed area).

The case.  The flat hexagon (edge L, vertices at (+-L, 0), centred at the origin) bonded at its
bottom to a substrate stretched about the bottom face's centre (0, 0): every bottom node at
X + (s_x X, s_y Y, 0), the top free.  The cut x = 0 of the bottom face is L sqrt(3) long (the
hexagon's width across its flats), the cut y = 0 2 L (vertex to vertex).
"""
import copy

import numpy as np
import pytest
from scipy.optimize import brentq

from endopipe.config import load_config
from endopipe.fem.elements.solid import SolidElementSet
from endopipe.fem.materials import NeoHookean
from endopipe.fem.newton import solve
from endopipe.fem.state import DofMap, State
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions
from endopipe.frame.mesh import write_mesh
from endopipe.frame.topology import write_topology
from endopipe.job.cases import run_case
from endopipe.job.cases.biaxial import bottom_face_centre_um, face_cut_length_um
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.job.post import filament_table
from endopipe.job.quantities import run_quantities
from endopipe.job.run import solver_options

from test_solid import box_tet4, to_tet10

G_PA, K_PA = 170.0, 2770.0


# ---- 1. closed form: homogeneous equibiaxial stretch of a block with a free top ---------------


def equibiaxial_closed_form(l, G=G_PA, K=K_PA):
    """(m, P11, sigma_xx) of F = diag(l, l, m) with P33 = 0 for W = G/2 (I1bar - 3) + K/2 (J - 1)^2."""

    def parts(m):
        J = l * l * m
        a = G * J ** (-2.0 / 3.0)
        return a, K * J * (J - 1.0) - a * (2.0 * l * l + m * m) / 3.0, J

    m = brentq(lambda m: parts(m)[0] * m + parts(m)[1] / m, 0.2, 3.0, xtol=1e-15)
    a, b, J = parts(m)
    p11 = a * l + b / l
    return m, p11, p11 * l / J


def test_equibiaxial_closed_form_is_the_material_law():
    """The closed form's stress is NeoHookean.first_piola at F = diag(l, l, m), with P33 = 0."""
    l = 1.07
    m, p11, sigma = equibiaxial_closed_form(l)
    P = NeoHookean(G_PA, K_PA).first_piola(np.diag([l, l, m])[None])[0]
    assert P[2, 2] == pytest.approx(0.0, abs=1e-9)
    assert P[0, 0] == pytest.approx(p11, rel=1e-12) and P[1, 1] == pytest.approx(p11, rel=1e-12)
    assert m < 1.0 and sigma > 0.0  # the block thins as it is stretched in plane


def tet10_block(K_pa=K_PA, G_pa=G_PA, L=2.0, H=0.5):
    """A neo-Hookean tet10 block L x L x H (um) at the origin: (L, H, nodes x, DofMap, element
    set, at(axis, value) -> the nodes on the plane x[axis] = value)."""
    x, conn = box_tet4((2, 2, 1), (L, L, H))
    x, conn, _ = to_tet10(x, conn)
    dm = DofMap(len(x), [])
    es = SolidElementSet("cyto", conn, x, dm.solid_element_dofs(conn), G_pa, K_pa)
    at = lambda axis, value: np.flatnonzero(np.isclose(x[:, axis], value))  # noqa: E731
    return L, H, x, dm, es, at


@pytest.mark.parametrize("s", [0.07, 0.3])
def test_block_under_equibiaxial_stretch_matches_the_closed_form(s):
    """Tet10 block L x L x H on the symmetry planes x = 0, y = 0 and the sliding bottom z = 0; the
    faces x = L and y = L get u_x = s L and u_y = s L (normal components only), the top is free.
    Thickness and edge force per unit length are the closed form's (homogeneous: exact)."""
    L, H, x, dm, es, at = tet10_block()
    held = np.concatenate([3 * at(0, 0.0), 3 * at(1, 0.0) + 1, 3 * at(2, 0.0) + 2])
    edge_x, edge_y = 3 * at(0, L), 3 * at(1, L) + 1
    step = LoadStep("biaxial", dirichlet=[Dirichlet(held, 0.0), Dirichlet(edge_x, s * L), Dirichlet(edge_y, s * L)],
                    n_increments=4)
    res = solve([es], dm, State.initial(x, 0), [step], SolverOptions(linear_solver="superlu", rtol=1e-10))
    m, p11, sigma_xx = equibiaxial_closed_form(1.0 + s)
    top = at(2, H)
    thickness = H + res.state.u_um[top, 2]
    np.testing.assert_allclose(thickness, m * H, rtol=1e-9)
    force_x, force_y = res.reaction(edge_x).sum(), res.reaction(edge_y).sum()
    current_length = (1.0 + s) * L
    assert force_x / current_length == pytest.approx(sigma_xx * m * H, rel=1e-8)
    assert force_y / current_length == pytest.approx(sigma_xx * m * H, rel=1e-8)
    assert force_x == pytest.approx(p11 * L * H, rel=1e-8)  # nominal stress x undeformed area
    print(f"s = {s}: thickness FE {thickness.mean():.10f} closed form {m * H:.10f} um; edge force FE "
          f"{force_x / current_length:.8f} closed form {sigma_xx * m * H:.8f} pN/um")


# ---- 2. the case on the CI flat mesh ----------------------------------------------------------


@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    """The CI config's flat cell: topology and mesh."""
    d = tmp_path_factory.mktemp("biaxial")
    cfg = load_config("config/ci.yaml")
    write_topology("flat", cfg, d / "flat.json", d / "flat.png")
    write_mesh("flat", cfg, d / "flat.json", d / "flat.vtu", d / "flat.npz", d / "flat_q.json")
    return cfg, load_mesh(d / "flat.npz"), load_topology(d / "flat.json")


STRETCH = 0.02


@pytest.fixture(scope="module")
def no_csk(flat):
    """no_CSK biaxial at 2% equibiaxial substrate strain (2 increments)."""
    cfg, mesh, topology = flat
    cfg = copy.deepcopy(cfg)
    cfg["cases"]["flat"]["biaxial"].update(stretch_x=STRETCH, stretch_y=STRETCH, n_increments=2,
                                           prestress_increments=1)
    model = build_cell_model("flat", cfg, mesh, topology, "no_CSK")
    out = run_case(model, "biaxial", cfg, solver_options(cfg, lambda msg: None, model))
    return cfg, model, out


def test_the_bottom_face_centre_and_its_cuts_are_the_hexagons(no_csk):
    cfg, model, _ = no_csk
    edge = cfg["geometry"]["flat"]["edge_um"]
    np.testing.assert_allclose(bottom_face_centre_um(model), [0.0, 0.0], atol=1e-9 * edge)
    assert face_cut_length_um(model, "bottom", 0, 0.0) == pytest.approx(np.sqrt(3.0) * edge, rel=1e-9)
    assert face_cut_length_um(model, "bottom", 1, 0.0) == pytest.approx(2.0 * edge, rel=1e-9)


def test_bottom_nodes_are_at_the_stretched_substrate_and_the_top_is_free(no_csk):
    """u = (s X, s Y, 0) at every bottom node (about the centre (0, 0)); no reaction on the top face."""
    _, model, out = no_csk
    bottom, top = model.face_nodes("bottom"), model.face_nodes("top")
    X = model.state0.x0_um[bottom]
    expected = np.column_stack([STRETCH * X[:, 0], STRETCH * X[:, 1], np.zeros(len(X))])
    np.testing.assert_allclose(out.result.state.u_um[bottom], expected, rtol=0, atol=1e-12)
    force = out.summary["substrate_force_x_pN"]
    top_dofs = (3 * top[:, None] + np.arange(3)).ravel()
    assert np.abs(out.result.residual[top_dofs]).max() < 1e-6 * force
    assert np.abs(out.result.f_ext[top_dofs]).max() == 0.0


def test_the_force_across_the_mid_lines_is_the_sum_of_the_reactions(no_csk):
    """Statics: the bottom reactions add up to zero (the top is free), so what the side x > 0
    takes (nodes on x = 0 half) is what the side x < 0 gives, in x and likewise in y; the
    substrate pulls the cell outwards (tension) on each side."""
    cfg, model, out = no_csk
    edge = cfg["geometry"]["flat"]["edge_um"]
    bottom = model.face_nodes("bottom")
    X = model.state0.x0_um[bottom]
    r = out.result.residual
    for axis, key, cut in ((0, "x", np.sqrt(3.0) * edge), (1, "y", 2.0 * edge)):
        reaction = r[3 * bottom + axis]
        on_line = np.isclose(X[:, axis], 0.0, atol=1e-9)
        positive = reaction[(X[:, axis] > 0) & ~on_line].sum() + 0.5 * reaction[on_line].sum()
        negative = reaction[(X[:, axis] < 0) & ~on_line].sum() + 0.5 * reaction[on_line].sum()
        force = out.summary[f"substrate_force_{key}_pN"]
        assert force > 0.0
        assert force == pytest.approx(positive, rel=1e-12)
        assert abs(reaction.sum()) < 1e-6 * force
        assert negative == pytest.approx(-force, rel=1e-5)
        assert out.summary[f"substrate_traction_{key}_pN_per_um"] == pytest.approx(force / cut, rel=1e-9)
    # equibiaxial on a hexagon: the two forces differ only by the cuts' shapes (within 15%)
    assert out.summary["substrate_force_x_pN"] == pytest.approx(out.summary["substrate_force_y_pN"], rel=0.15)


def test_the_run_quantities_of_a_biaxial_run(no_csk):
    cfg, model, out = no_csk
    q = run_quantities(model, "biaxial", cfg, out, filament_table(model, out.result.state, out.result.load))
    assert q["max_deformation"]["value"] == pytest.approx(STRETCH, rel=1e-12)
    assert q["reaction_force_at_max"]["value"] == out.summary["substrate_force_x_pN"]
    assert out.curve[-1]["step"] == "biaxial" and out.curve[-1]["force_pN"] == out.summary["substrate_force_x_pN"]
    assert q["substrate_traction_x_pN_per_um"]["unit"] == "pN/um"
    for key in ("cytoplasm_max_shear_strain", "cytoplasm_max_shear_strain_yz", "nucleus_max_eps1",
                "cell_volume_change"):
        assert np.isfinite(q[key]["value"]), key
    # no_CSK: the prestress leaves the bonded cell unloaded
    assert abs(out.summary["prestress_substrate_force_x_pN"]) < 1e-6 * out.summary["substrate_force_x_pN"]


# ---- 3. the bonded no_CSK case under mesh refinement ------------------------------------------


def _no_csk_at_size(tmp_path, size_factor):
    cfg = load_config("config/ci.yaml")
    cfg["mesh"]["size_factor"] = size_factor
    cfg["cases"]["flat"]["biaxial"].update(n_increments=2, prestress_increments=1)  # 7%, the default
    d = tmp_path / f"size_{size_factor:g}"
    d.mkdir()
    write_topology("flat", cfg, d / "flat.json", d / "flat.png")
    write_mesh("flat", cfg, d / "flat.json", d / "flat.vtu", d / "flat.npz", d / "flat_q.json")
    model = build_cell_model("flat", cfg, load_mesh(d / "flat.npz"), load_topology(d / "flat.json"), "no_CSK")
    out = run_case(model, "biaxial", cfg, solver_options(cfg, lambda msg: None, model))
    q = run_quantities(model, "biaxial", cfg, out, filament_table(model, out.result.state, out.result.load))
    return {k: v["value"] for k, v in q.items() if isinstance(v["value"], float)}, len(model.state0.x0_um)


def test_the_bonded_no_csk_case_converges_under_mesh_refinement(tmp_path):
    """Element size halved (size factor 2 -> 1, the paper's density; about 4x the equations): the
    substrate forces move by 0.4% and the nucleus strains by 1.2% at most (measured), inside the
    paper's own 3-4% for halving h (Section 2.5).  The peak cytoplasm shear strain sits
    at the bonded bottom edge, a corner singularity, and is left out."""
    coarse, n_coarse = _no_csk_at_size(tmp_path, 2.0)
    fine, n_fine = _no_csk_at_size(tmp_path, 1.0)
    assert n_fine > 3 * n_coarse  # a real refinement
    change = {k: abs(fine[k] / coarse[k] - 1.0) for k in ("substrate_force_x_pN", "substrate_force_y_pN",
                                                         "nucleus_max_eps1", "nucleus_min_eps3",
                                                         "nucleus_eps1_p99", "nucleus_eps3_p01")}
    print({k: f"{v:.2%}" for k, v in change.items()})
    assert change["substrate_force_x_pN"] < 0.01 and change["substrate_force_y_pN"] < 0.01
    assert max(change[k] for k in change if k.startswith("nucleus")) < 0.035
