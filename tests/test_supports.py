"""What the suspended cell's supports carry between the plates.

A support that carries force puts a point load on the continuum and, with it, a strain
concentration at the supported node.  Between bonded plates (the default) each plate ties the
pole it touches, so only the spin about the load axis needs a support, and only until the
plates tie a third node: a determinate support whose reaction is the moment of the
pseudo-viscous forces about the axis (zero on a cell without them).  With `pole_support: free`
between frictionless plates the in-plane supports are a determinate set (centre (x, y),
(R, 0, 0) (y)); with `pinned` the pins carry the load that keeps the cell from reorienting.
"""
import numpy as np
import pytest

from endopipe.config import load_config
from endopipe.job.cases import run_case
from endopipe.job.cases.sphere_supports import sphere_supports
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.job.run import solver_options

from conftest import COARSE


def compress(frame, variant: str, pole_support: str, plate_contact: str = "frictionless", n_increments: int = 4):
    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(compression=0.3, n_increments=n_increments, prestress_increments=2,
                                                     pole_support=pole_support, plate_contact=plate_contact)
    model = build_cell_model("suspended", cfg, load_mesh(frame / "m.npz"), load_topology(frame / "t.json"), variant)
    options = solver_options(cfg, lambda msg: None, model)
    return model, run_case(model, "compression", cfg, options)


def support_reactions_pN(model, outcome, pole_support: str):
    dofs = np.concatenate([np.asarray(bc.dofs) for bc in
                           sphere_supports(model, with_z=False, pin_pole=pole_support == "pinned")])
    return np.abs(outcome.result.residual[dofs])


@pytest.mark.parametrize("pole_support, plate_contact", [("free", "bonded"), ("pinned", "frictionless")])
def test_bonded_plates_need_only_a_spin_support_that_carries_nothing(coarse_sphere_frame, pole_support, plate_contact):
    """The symmetric problem: the continuum cell (no_CSK: no pseudo-viscous force) between
    plates, in increments small enough that bonded plates tie only the poles for the first ones
    (the spin support holds there).  Between bonded plates the supports carry at most 1e-6 of
    the plate force, and the plates release the spin support once they tie a third node; the
    former default, the pole pin between frictionless plates, carries more on this unstructured
    mesh.  (With bonded plates a pin of the top pole coincides with the bond there.)"""
    model, outcome = compress(coarse_sphere_frame, "no_CSK", pole_support, plate_contact, n_increments=60)
    plate = abs(outcome.curve[-1]["force_pN"])
    spin = outcome.summary.get("spin_support_reaction_max_pN", 0.0)
    # every DOF held at the end but not tied to a plate: the pin, if any (the spin support is
    # released by then: the plates hold the spin)
    tied = {3 * n + k for name in ("top", "bottom") for n in outcome.result.contact_active[name] for k in range(3)}
    others = np.array([d for d in outcome.result.constrained_dofs if int(d) not in tied], dtype=np.int64)
    other = np.abs(outcome.result.residual[others]).max(initial=0.0)
    print(f"{plate_contact}, no_CSK, pole {pole_support}: spin {spin / plate:.3g}, other supports "
          f"{other / plate:.3g} of the plate force")
    assert plate > 100.0
    assert len(outcome.result.contact_active["top"]) >= 3  # the plates reached more than the poles
    if plate_contact == "bonded":
        assert outcome.summary["spin_support_held_passes"] >= 1  # it held at converged states
        assert spin <= 1e-6 * plate
        assert other <= 1e-6 * plate
        # nothing else holds the cell: the top and bottom plate forces balance
        force_bottom = outcome.curve[-1]["force_bottom_pN"]
        assert abs(abs(force_bottom) - plate) <= 1e-6 * plate
    else:
        assert other > 1e-6 * plate


def test_bonded_spin_support_balances_only_the_pseudo_viscous_forces(coarse_sphere_frame):
    """On the hybrid cell (MT network stabilised) the spin support's reaction stays below the
    pseudo-viscous forces it balances (< 1 pN), and every node a plate tied is on it."""
    model, outcome = compress(coarse_sphere_frame, "hybrid", "free", "bonded")
    plate = abs(outcome.curve[-1]["force_pN"])
    stabilisation = max(r["stabilization_force_max_pN"] for r in outcome.curve)
    print("bonded, hybrid: spin support", outcome.summary["spin_support_reaction_max_pN"], "stabilisation", stabilisation)
    assert outcome.summary["spin_support_reaction_max_pN"] <= max(1.0, 10 * stabilisation)
    top = outcome.result.contact_planes["top"]
    nodes = np.array(sorted(outcome.result.contact_active["top"]))
    assert top.mode == "bonded" and nodes.size >= 3
    np.testing.assert_allclose(outcome.result.state.x_um[nodes, 2], top.end_um, atol=1e-9)
    assert plate > 100.0


def test_free_pole_supports_carry_no_load_between_frictionless_plates(coarse_sphere_frame):
    model, outcome = compress(coarse_sphere_frame, "no_AF", "free")
    plate = abs(outcome.curve[-1]["force_pN"])
    reactions = support_reactions_pN(model, outcome, "free")
    print("free, no_AF: support reactions / plate force", reactions.max() / plate)
    assert plate > 100.0  # the plates press the cell
    # the supports balance only the pseudo-viscous forces (MT network and pole), each < 1 pN
    assert reactions.max() <= 1e-3 * plate, (reactions, plate)


def test_pinned_pole_carries_load(coarse_sphere_frame):
    """The pin holds the hybrid cell (asymmetric cytoskeleton) against reorienting."""
    model, outcome = compress(coarse_sphere_frame, "hybrid", "pinned")
    reactions = support_reactions_pN(model, outcome, "pinned")
    plate = abs(outcome.curve[-1]["force_pN"])
    print("pinned, hybrid: support reactions / plate force", reactions.max() / plate)
    assert reactions.max() > 1e-2 * plate


def test_held_plates_with_free_pole_carry_no_reaction_and_keep_their_nodes(coarse_sphere_frame):
    """The reading of the paper's Section 2.2.1 ("fixed in its central node", "vertical
    displacements were prescribed on both top and bottom sides to flatten the area being in
    contact"): pole free, plates `held`.  On the hybrid cell the supports carry nothing beyond
    the pseudo-viscous forces, every node a plate has reached lies on it at the end, and the
    plate pulls on none of them by more than it pushes in all (summary plate_pulling_force_pN)."""
    model, outcome = compress(coarse_sphere_frame, "hybrid", "free", "held")
    plate = abs(outcome.curve[-1]["force_pN"])
    reactions = support_reactions_pN(model, outcome, "free")
    print("free, held, hybrid: support reactions / plate force", reactions.max() / plate,
          "pulling", outcome.summary["plate_pulling_force_pN"])
    assert plate > 100.0
    assert reactions.max() <= 1e-3 * plate, (reactions, plate)
    top = outcome.result.contact_planes["top"]
    nodes = np.array(sorted(outcome.result.contact_active["top"]))
    assert top.mode == "held" and nodes.size >= 3
    np.testing.assert_allclose(outcome.result.state.x_um[nodes, 2], top.end_um, atol=1e-9)
    assert 0.0 <= outcome.summary["plate_pulling_force_pN"] < plate
