"""What the suspended cell's supports carry between the plates.

A support that carries force puts a point load on the continuum and, with it, a strain
concentration at the supported node.  With `pole_support: free` the in-plane supports are a
determinate set (centre (x, y), (R, 0, 0) (y)), so their reactions must vanish at equilibrium
up to the pseudo-viscous force that stands in for a pole pin; with the default `pinned` the
pins carry the load that keeps the cell from reorienting (here measured, not bounded).
"""
import numpy as np

from endopipe.config import load_config
from endopipe.job.loadcases import _sphere_supports, run_case
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.job.run import solver_options

from conftest import COARSE


def compress(frame, variant: str, pole_support: str, plate_contact: str = "frictionless"):
    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["compression"].update(compression=0.3, n_increments=4, prestress_increments=2,
                                                     pole_support=pole_support, plate_contact=plate_contact)
    model = build_cell_model("suspended", cfg, load_mesh(frame / "m.npz"), load_topology(frame / "t.json"), variant)
    options = solver_options(cfg, lambda msg: None, model)
    return model, run_case(model, "compression", cfg, options)


def support_reactions_pN(model, outcome, pole_support: str):
    dofs = np.concatenate([np.asarray(bc.dofs) for bc in
                           _sphere_supports(model, with_z=False, pin_pole=pole_support == "pinned")])
    return np.abs(outcome.result.residual[dofs])


def test_free_pole_supports_carry_no_load_between_plates(coarse_sphere_frame):
    model, outcome = compress(coarse_sphere_frame, "no_AF", "free")
    plate = abs(outcome.curve[-1]["force_pN"])
    reactions = support_reactions_pN(model, outcome, "free")
    print("free, no_AF: support reactions / plate force", reactions.max() / plate)
    assert plate > 100.0  # the plates press the cell
    # the supports balance only the pseudo-viscous forces (MT network and pole), each < 1 pN
    assert reactions.max() <= 1e-3 * plate, (reactions, plate)


def test_pinned_pole_carries_load(coarse_sphere_frame):
    """The default pin holds the hybrid cell (asymmetric cytoskeleton) against reorienting."""
    model, outcome = compress(coarse_sphere_frame, "hybrid", "pinned")
    reactions = support_reactions_pN(model, outcome, "pinned")
    plate = abs(outcome.curve[-1]["force_pN"])
    print("pinned, hybrid: support reactions / plate force", reactions.max() / plate)
    assert reactions.max() > 1e-2 * plate


def test_the_papers_supports_carry_no_reaction_and_the_plates_keep_their_nodes(coarse_sphere_frame):
    """The defaults, the paper's Section 2.2.1 ("fixed in its central node", "vertical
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
