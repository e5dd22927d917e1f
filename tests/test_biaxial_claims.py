"""The two published claims about biaxial stretch (`endopipe.results.biaxial_claims`): their
closed forms, the tables and verdicts built on study results, the config checks of their
studies, and the modulus scaling the second claim rests on.  Units: um, pN, Pa (= pN/um^2).

Closed form of the first claim.  A homogeneous neo-Hookean block stretched equibiaxially with a
free top takes F = diag(l, l, m) (tests/test_biaxial.py); compressed between sliding faces to
lambda_z = 1 / l^2 it takes F = diag(c, c, 1 / l^2) with P11(c) = 0.  Incompressible (K >> G):
m = 1 / l^2 and c = l, one deformation; compressible (ours, K / G = 16.3): c < l.
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

from endopipe.config import ConfigError, load_config, validate_config
from endopipe.config.studies import expand_studies
from endopipe.fem.newton import solve
from endopipe.fem.state import State
from endopipe.fem.steps import Dirichlet, LoadStep, SolverOptions
from endopipe.frame.mesh import write_mesh
from endopipe.frame.topology import write_topology
from endopipe.job.cases import run_case
from endopipe.job.cases.slab_compression import incompressible_thickness_strain
from endopipe.job.model import build_cell_model, load_mesh, load_topology
from endopipe.job.run import solver_options
from endopipe.results import biaxial_claims as claims
from endopipe.results.validation import validate

from test_biaxial import tet10_block

G_PA = 170.0


def test_the_incompressible_thickness_strain():
    assert incompressible_thickness_strain(0.07, 0.07) == pytest.approx(1.0 - 1.0 / 1.07 ** 2, rel=1e-15)
    assert incompressible_thickness_strain(0.07, 0.0) == pytest.approx(0.07 / 1.07, rel=1e-15)
    assert incompressible_thickness_strain(0.0, 0.0) == 0.0


def _solve(dm, es, x, dirichlet):
    return solve([es], dm, State.initial(x, 0), [LoadStep("load", dirichlet=dirichlet, n_increments=4)],
                 SolverOptions(linear_solver="superlu", rtol=1e-10)).state.u_um


@pytest.mark.parametrize("K_over_G, lateral_tol", [(1e4, 2e-4), (2770.0 / 170.0, None)])
def test_compression_to_the_incompressible_thickness_strain_is_the_stretch_only_when_incompressible(
        K_over_G, lateral_tol):
    """FE blocks (homogeneous: exact): 7% equibiaxial stretch with a free top, and compression to
    1 - 1/1.07^2 between sliding faces.  Nearly incompressible: the compressed block's lateral
    stretch is the stretch's 1.07 and the stretched block's thickness 1/1.07^2; with our
    cytoplasm's K/G = 16.3 the compressed block expands laterally by 6% less (log strain)."""
    s = 0.07
    L, H, x, dm, es, at = tet10_block(K_over_G * G_PA, G_PA)
    sym = [Dirichlet(3 * at(0, 0.0), 0.0), Dirichlet(3 * at(1, 0.0) + 1, 0.0), Dirichlet(3 * at(2, 0.0) + 2, 0.0)]
    stretched = _solve(dm, es, x, sym + [Dirichlet(3 * at(0, L), s * L), Dirichlet(3 * at(1, L) + 1, s * L)])
    squeeze = -incompressible_thickness_strain(s, s) * H
    compressed = _solve(dm, es, x, sym + [Dirichlet(3 * at(2, H) + 2, squeeze)])
    thickness_stretch = 1.0 + stretched[at(2, H), 2].mean() / H
    lateral_compression = 1.0 + compressed[at(0, L), 0].mean() / L
    if lateral_tol is not None:
        assert lateral_compression == pytest.approx(1.0 + s, rel=lateral_tol)
        assert thickness_stretch == pytest.approx(1.0 / (1.0 + s) ** 2, rel=lateral_tol)
    else:
        ratio = math.log(lateral_compression) / math.log(1.0 + s)
        assert 0.9 < ratio < 0.97  # closed form 0.943
        assert thickness_stretch > 1.0 / (1.0 + s) ** 2 + 0.01  # the stretched block thins less (0.886)


# ---- the tables and verdicts on study summaries -------------------------------------------------


def _summary_rows(point, case, variant, values):
    return [{"study": "s", "point": point, "model": "flat", "case": case, "variant": variant,
             "quantity": q, "value": v, "unit": "1"} for q, v in values.items()]


def _equivalence_summary(eps1_compression, variants=("hybrid", "no_CSK")):
    rows = []
    for variant in variants:
        rows += _summary_rows("bonded_bottom", "biaxial", variant, {
            "nucleus_max_eps1": 0.06, "nucleus_min_eps3": -0.10, "nucleus_eps1_p99": 0.058, "nucleus_eps3_p01": -0.098,
            "cell_volume_change": 0.0, "stretch_x": 0.07, "stretch_y": 0.07, "max_deformation": 0.07})
        rows += _summary_rows("bonded_bottom", "compression", variant, {
            "nucleus_max_eps1": eps1_compression, "nucleus_min_eps3": -0.10, "nucleus_eps1_p99": 0.058,
            "nucleus_eps3_p01": -0.098, "cell_volume_change": -0.1, "max_deformation": 0.1266})
    return pd.DataFrame(rows)


def test_the_equivalence_table_pairs_stretch_and_compression_of_a_variant():
    table = claims.equivalence_table(_equivalence_summary(0.03))
    row = table[(table.variant == "hybrid") & (table.quantity == "nucleus_max_eps1")].iloc[0]
    assert (row.biaxial, row.compression) == (0.06, 0.03)
    assert row.relative_difference == pytest.approx(-0.5)
    assert row.compression_to == 0.1266 and row.biaxial_stretch_x == 0.07
    volume = table[(table.variant == "hybrid") & (table.quantity == "cell_volume_change")].iloc[0]
    assert math.isnan(volume.relative_difference) and volume.difference == pytest.approx(-0.1)


@pytest.mark.parametrize("eps1_compression, verdict", [(0.06, "agrees"), (0.06 * 0.86, "agrees"),
                                                       (0.06 * 0.84, "differs"), (0.01, "differs")])
def test_the_equivalence_verdict_is_the_largest_nucleus_strain_difference_against_the_tolerance(
        eps1_compression, verdict):
    table = claims.equivalence_table(_equivalence_summary(eps1_compression))
    got = claims.equivalence_verdict(table, "hybrid", 0.15)
    assert got["verdict"] == verdict
    assert got["ours"] == pytest.approx(abs(eps1_compression / 0.06 - 1.0))
    assert claims.equivalence_verdict(table, "no_AF", 0.15)["verdict"] == "not computed"


def _modulus_summary(scaled_change, ratio_change):
    rows = []
    for point, change in (("default", 0.0), ("moduli_x0.5", -scaled_change), ("moduli_x2", scaled_change),
                          ("nucleus_ratio_x0.5", ratio_change), ("nucleus_ratio_x2", -ratio_change)):
        rows += _summary_rows(point, "biaxial", "no_CSK", {
            "nucleus_max_eps1": 0.13 * (1 + change), "nucleus_min_eps3": -0.23 * (1 + change),
            "nucleus_eps1_p99": 0.128, "nucleus_eps3_p01": -0.228, "reaction_force_at_max": 9e4 * (1 + 3 * change)})
    return pd.DataFrame(rows)


@pytest.mark.parametrize("scaled, ratio, verdict", [(0.02, 0.3, "agrees"), (0.0, 0.0, "differs"),
                                                    (0.2, 0.3, "differs"), (0.02, 0.05, "differs")])
def test_the_modulus_verdict_needs_both_halves_of_the_claim(scaled, ratio, verdict):
    """Insensitive to the moduli scaled together (<= 10%) and sensitive to the ratio (> 10%)."""
    got = claims.modulus_verdict(claims.modulus_table(_modulus_summary(scaled, ratio)), "no_CSK", 0.1)
    assert got["verdict"] == verdict
    assert got["ours"] == pytest.approx(scaled) and got["ratio"] == pytest.approx(ratio)


def test_the_claim_rows_are_not_computed_without_their_studies(tmp_path):
    cfg = load_config("config/ci.yaml")
    pd.DataFrame([{"model": "flat", "case": "biaxial", "variant": "hybrid", "quantity": "converged", "value": 1.0,
                   "unit": "1"}]).to_csv(tmp_path / "summary.csv", index=False)
    pd.DataFrame([{"model": "flat", "case": "biaxial", "variant": "hybrid", "status": "converged",
                   "message": ""}]).to_csv(tmp_path / "status.csv", index=False)
    table = validate(cfg, tmp_path / "summary.csv", tmp_path / "status.csv", tmp_path)
    rows = table[table["id"].str.startswith("claim_")]
    assert len(rows) == 4 and set(rows.verdict) == {"not computed"}
    modulus_csv = tmp_path / "moduli.csv"
    _modulus_summary(0.02, 0.3).to_csv(modulus_csv, index=False)
    table = validate(cfg, tmp_path / "summary.csv", tmp_path / "status.csv", tmp_path,
                     claim_study_summaries={"modulus_insensitivity": modulus_csv})
    row = table.set_index("id").loc["claim_modulus_insensitivity_no_CSK"]
    assert row.verdict == "agrees" and row.ours == pytest.approx(0.02)


# ---- the config: scaled study values, the claim studies' checks ---------------------------------


def test_a_scaled_study_value_follows_the_main_configs_value():
    cfg = validate_config({"materials": {"nucleus": {"shear_modulus_Pa": 1000.0}},
                           "studies": {"soft": {"runs": ["flat/biaxial/no_CSK"], "points": {
                               "half": {"materials.nucleus.shear_modulus_Pa": {"times": 0.5}}}}}})
    (point,) = [p for p in expand_studies(cfg) if p.study == "soft"]
    assert point.config["materials"]["nucleus"]["shear_modulus_Pa"] == 500.0


@pytest.mark.parametrize("value, words", [({"times": -1.0}, "positive finite number"),
                                          ({"times": "half"}, "positive finite number"),
                                          ({"times": 0.5, "plus": 1}, "the one key times")])
def test_a_bad_scale_factor_is_rejected_naming_the_point_and_key(value, words):
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"soft": {"runs": ["flat/biaxial/no_CSK"],
                                              "points": {"half": {"materials.nucleus.shear_modulus_Pa": value}}}}})
    (line,) = info.value.problems
    assert line.startswith("studies.soft.points.half.materials.nucleus.shear_modulus_Pa:") and words in line


def test_only_a_number_setting_can_be_scaled():
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"soft": {"runs": ["flat/compression/no_CSK"],
                                              "points": {"half": {"cases.flat.compression.plates": {"times": 2}}}}}})
    assert "only a number setting can be scaled" in " ".join(info.value.problems)


def test_the_compression_as_stretch_study_must_pair_runs_and_compress_to_the_stretch():
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"compression_as_stretch": {
            "runs": ["flat/biaxial/hybrid", "flat/compression/no_CSK"], "points": {"a": {}}}}})
    text = "\n".join(info.value.problems)
    assert "studies.compression_as_stretch.runs:" in text and "of one variant" in text
    assert "cases.flat.compression.compression_from_biaxial: true" in text


def test_the_modulus_study_must_have_its_five_points():
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"biaxial_moduli": {"runs": ["flat/biaxial/no_CSK"], "points": {"default": {}}}}})
    (line,) = info.value.problems
    assert line.startswith("studies.biaxial_moduli.points:") and "missing: moduli_x0.5, moduli_x2" in line


def test_compression_from_biaxial_must_be_a_bool():
    with pytest.raises(ConfigError) as info:
        validate_config({"cases": {"flat": {"compression": {"compression_from_biaxial": "yes"}}}})
    assert info.value.problems[0].startswith("cases.flat.compression.compression_from_biaxial:")


# ---- on the CI flat cell: every modulus scaled -> the same deformation --------------------------


@pytest.fixture(scope="module")
def flat(tmp_path_factory):
    d = tmp_path_factory.mktemp("claims")
    cfg = load_config("config/ci.yaml")
    cfg["cases"]["flat"]["biaxial"].update(stretch_x=0.05, stretch_y=0.05, n_increments=2, prestress_increments=1)
    write_topology("flat", cfg, d / "flat.json", d / "flat.png")
    write_mesh("flat", cfg, d / "flat.json", d / "flat.vtu", d / "flat.npz", d / "flat_q.json")
    return cfg, load_mesh(d / "flat.npz"), load_topology(d / "flat.json")


def _no_csk_biaxial(flat, scale):
    cfg, mesh, topology = flat
    cfg = copy.deepcopy(cfg)
    for part, key in (("cytoplasm", "shear_modulus_Pa"), ("cytoplasm", "bulk_modulus_Pa"), ("nucleus", "shear_modulus_Pa"),
                      ("nucleus", "bulk_modulus_Pa"), ("membrane", "shear_modulus_Pa")):
        cfg["materials"][part][key] *= scale
    model = build_cell_model("flat", cfg, mesh, topology, "no_CSK")
    return run_case(model, "biaxial", cfg, solver_options(cfg, lambda msg: None, model))


def test_every_modulus_scaled_leaves_the_stretched_cell_as_it_was(flat):
    """Displacement-driven and every material scaled by 3 (cytoplasm, nucleus, membrane): the same
    displacements to the solver's tolerance, forces x 3.  This is why the claim can hold at all,
    and why the membrane (not scaled by the claim's 'moduli') and the cytoskeleton's prestress
    (a force) are what can break it."""
    base, stiff = _no_csk_biaxial(flat, 1.0), _no_csk_biaxial(flat, 3.0)
    u0, u1 = base.result.state.u_um, stiff.result.state.u_um
    assert np.abs(u1 - u0).max() < 1e-6 * np.abs(u0).max()
    assert stiff.summary["substrate_force_x_pN"] == pytest.approx(3.0 * base.summary["substrate_force_x_pN"], rel=1e-6)


@pytest.mark.parametrize("eps1_compression, words", [(0.06, "is an approximate equivalent"),
                                                     (0.03, "is not an approximate equivalent")])
def test_the_equivalence_sentence_says_the_verdict_and_the_figures(eps1_compression, words):
    sentence = claims.equivalence_sentence(claims.equivalence_table(_equivalence_summary(eps1_compression)), 0.15)
    assert words in sentence and "12.66%" in sentence and "7% biaxial stretch" in sentence
    assert f"eps1 is {eps1_compression / 0.06 - 1:+.0%}" in sentence
    assert claims.equivalence_sentence(claims.equivalence_table(pd.DataFrame(columns=["point", "variant", "case"])),
                                       0.15) == ""
