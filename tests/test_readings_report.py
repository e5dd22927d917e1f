"""The report section "The cytoskeleton readings" (endopipe.results.readings_report) and the picture of the
prestressed network (endopipe.results.pictures.network).

Data: tests/data/readings_ci_study_summary.csv, the study_summary.csv of a CI run of the study
`readings` (tension only; hybrid, no_AF, no_CSK; the quantities the table uses), and synthetic
study summaries built to fall on either side of each claim's threshold.
"""
import re
from pathlib import Path

import meshio
import numpy as np
import pandas as pd
import pytest

from endopipe.config import validate_config
from endopipe.results.readings_report import NOT_RUN, claim_sentences, readings_section, readings_table
from endopipe.results.pictures.network import network_lines, render_prestressed_network
from endopipe.results.pictures.state_vtu import read_vtu

DATA = Path(__file__).parent / "data" / "readings_ci_study_summary.csv"
COLS = ["study", "point", "swept_key", "swept_value", "point_overrides", "model", "case", "variant", "quantity",
        "value", "unit"]


def _rows(point, case, variant, quantities, overrides="", study="readings_tension"):
    """Long rows of one run of one point; quantities {name: value}, converged=1 unless given."""
    q = {"converged": 1.0, **quantities}
    return [(study, point, "point", point, overrides, "suspended", case, variant, k, v, "") for k, v in q.items()]


def _frame(*row_lists):
    return pd.DataFrame([r for rows in row_lists for r in rows], columns=COLS)


def _prestress(mt_compression_pN, af_mean_pN, fraction=0.03, fa_um=0.8, volume=-0.07):
    return {"prestress_MT_max_compression_pN": mt_compression_pN, "prestress_AF_force_mean_pN": af_mean_pN,
            "prestress_AF_force_fraction": fraction, "prestress_fa_displacement_mean_um": fa_um,
            "prestress_cell_volume_change": volume}


def _point(name, *, mt=10.0, af=100.0, no_mt=None, no_csk=None, no_af=None, no_af_failed=False,
           hybrid_failed=False, mt_axial_pN=20.0, force_pN=50000.0, case="tension"):
    """One reading's runs in `case`: hybrid (prestress, force, MT force), and the knockouts given."""
    if hybrid_failed:
        rows = _rows(name, case, "hybrid", {"converged": 0.0})
    else:
        rows = _rows(name, case, "hybrid", {**_prestress(mt, af), "reaction_force_at_max": force_pN,
                                            "force_ratio_to_hybrid": 1.0, "MT_max_axial_force_pN": mt_axial_pN,
                                            "fa_bonded_count": 0.0, "nucleus_max_eps1": 0.25})
    for variant, ratio in (("no_MT", no_mt), ("no_CSK", no_csk), ("no_AF", no_af)):
        if ratio is not None:
            rows += _rows(name, case, variant, {"force_ratio_to_hybrid": ratio})
    if no_af_failed:
        rows += _rows(name, case, "no_AF", {"converged": 0.0})
    return rows


def _sentence(sentences, start):
    hits = [s for s in sentences if s.startswith(start)]
    assert len(hits) == 1, (start, sentences)
    return hits[0]


def _between(text, start, end):
    """The part of `text` after `start` up to `end` (or the end of the text)."""
    tail = text.split(start, 1)[1]
    return tail.split(end, 1)[0] if end in tail else tail


@pytest.fixture
def cfg(default_config):
    return default_config


# ---------------------------------------------------------------------------- the table
def test_table_of_the_ci_study_has_the_paper_first_then_every_point():
    table = readings_table([pd.read_csv(DATA)])
    assert table["reading"].tolist() == ["paper", "default", "mt_single_beam", "fa_prism_proportions",
                                         "axis_along_diameter", "actin_first"]
    t = table.set_index("reading")
    assert t.at["paper", "tension: no_CSK/hybrid"] == pytest.approx(0.34)
    assert t.at["paper", "tension: force at 50% (nN)"] == pytest.approx(76.5)
    assert t.at["paper", "compression: no_AF/hybrid"] == pytest.approx(0.80)
    assert t.at["paper", "compression: nucleus eps1"] == pytest.approx(0.18)
    assert np.isnan(t.at["paper", "tension: no_MT/hybrid"])  # the paper gives no number
    assert t.at["default", "what it changes"].startswith("nothing")
    assert t.at["mt_single_beam", "what it changes"] == "topology.mt_element=single_beam"
    assert t.at["default", "prestress from"] == "tension"
    assert t.at["default", "FA displacement mean (um)"] == pytest.approx(0.8639765, rel=1e-5)
    assert t.at["default", "AF prestress retained (fraction)"] == pytest.approx(0.0270816, rel=1e-5)
    assert t.at["default", "largest MT compression (pN)"] == pytest.approx(23.7986056, rel=1e-5)
    assert t.at["default", "tension: force at 50% (nN)"] == pytest.approx(61.3696678, rel=1e-5)
    assert t.at["default", "tension: no_CSK/hybrid"] == pytest.approx(0.7149743, rel=1e-5)
    assert t.at["axis_along_diameter", "tension: no_AF/hybrid"] == pytest.approx(1.2495677, rel=1e-5)
    assert np.isnan(t.at["default", "compression: no_CSK/hybrid"])  # not run in CI


def test_a_failed_run_shows_in_failed_runs_and_leaves_its_values_blank():
    table = readings_table([pd.read_csv(DATA)]).set_index("reading")
    assert table.at["mt_single_beam", "failed runs"] == "tension/hybrid"
    assert "tension/hybrid" not in table.at["mt_single_beam", "converged runs"]
    assert table.at["default", "failed runs"] == "none"
    assert np.isnan(table.at["mt_single_beam", "tension: force at 50% (nN)"])
    assert np.isnan(table.at["mt_single_beam", "largest MT compression (pN)"])


def test_tension_and_compression_studies_make_one_row_per_point_prestress_from_compression_when_needed():
    tension = _frame(_point("default", mt=5.0), _point("mt_single_beam", hybrid_failed=True))
    compression = _frame(_point("default", mt=7.0, no_csk=0.6, case="compression"),
                         _point("mt_single_beam", mt=9.0, no_af=0.8, case="compression"),
                         _point("pole_free", mt=11.0, case="compression"))
    compression["study"] = "readings_compression"
    table = readings_table([tension, compression]).set_index("reading")
    assert table.index.tolist() == ["paper", "default", "mt_single_beam", "pole_free"]
    assert table.at["default", "prestress from"] == "tension"
    assert table.at["default", "largest MT compression (pN)"] == 5.0
    assert table.at["default", "compression: no_CSK/hybrid"] == 0.6
    # its tension hybrid failed: the prestressed state of the compression hybrid
    assert table.at["mt_single_beam", "prestress from"] == "compression"
    assert table.at["mt_single_beam", "largest MT compression (pN)"] == 9.0
    assert table.at["pole_free", "largest MT compression (pN)"] == 11.0
    assert np.isnan(table.at["pole_free", "tension: force at 50% (nN)"])


def test_no_study_gives_the_paper_row_and_one_sentence_saying_so(cfg):
    table = readings_table([])
    assert table["reading"].tolist() == ["paper"]
    assert claim_sentences(table, cfg) == [NOT_RUN]


# ---------------------------------------------------------------------------- the claims
def test_mt_balance_claim_needs_mt_compression_at_least_the_mean_af_force(cfg):
    data = _frame(_point("weak_mt", mt=1.0, af=200.0), _point("default", mt=20.0, af=200.0),
                  _point("strong_mt", mt=250.0, af=200.0), _point("equal", mt=200.0, af=200.0),
                  _point("weak_too", mt=2.0, af=200.0))
    # the default in the middle of the not-reproducing readings, the others with another prestress
    data.loc[(data.point != "default") & (data.quantity == "prestress_AF_force_fraction"), "value"] = 0.5
    s = _sentence(claim_sentences(readings_table([data]), cfg), '"The prestress in AFs is balanced mainly by MTs"')
    yes, no = _between(s, "Reproduced by:", "Not reproduced by:"), _between(s, "Not reproduced by:", ": there")
    assert "strong_mt" in yes and "equal" in yes and "default" not in yes
    assert "default" in no and "weak_mt" in no and "weak_too" in no and "strong_mt" not in no
    # the mechanism quotes the default's retained prestress and FA displacement
    assert "collapses" in s and "(default:" in s and "3.0%" in s and "0.8 um" in s and "50.0%" not in s


def test_shape_stability_claim_needs_no_af_to_fail_while_hybrid_converges(cfg):
    data = _frame(_point("unstable", no_af_failed=True), _point("default", no_af=0.7),
                  _point("both_fail", hybrid_failed=True, no_af_failed=True))
    s = _sentence(claim_sentences(readings_table([data]), cfg), 'The prestress "essential for the cell shape')
    yes, no = _between(s, "Reproduced by:", "Not reproduced by:"), _between(s, "Not reproduced by:", "Cannot tell")
    assert "unstable" in yes and "default" not in yes
    assert "default" in no and "continuum alone keeps the shape" in no and "unstable" not in no
    assert "both_fail" in _between(s, "Cannot tell", "\n") and "both_fail" not in yes + no


def test_mt_tension_claim_reads_significant_as_a_ten_percent_drop(cfg):
    data = _frame(_point("mt_matter", no_mt=0.85), _point("at_limit", no_mt=0.9),
                  _point("default", no_mt=0.99, mt_axial_pN=50.0, force_pN=50000.0), _point("untested"))
    s = _sentence(claim_sentences(readings_table([data]), cfg), '"a significant contribution of MTs')
    assert "10% drop" in s and "<= 0.9" in s
    yes, no = _between(s, "Reproduced by:", "Not reproduced by:"), _between(s, "Not reproduced by:", ";")
    assert "mt_matter" in yes and "at_limit" in yes and "default" not in yes
    assert "default (0.99)" in no and "mt_matter" not in no
    assert "default 50 pN = 0.10%" in s and "slack" in s  # the mechanism: the MTs' share of the force
    assert "untested" in _between(s, "not tested", "\n")


def test_knockout_ratio_claim_uses_the_config_tolerance_and_names_the_lowest_ratio(cfg):
    assert cfg["validation"]["tolerances"]["ko_susp_tens_nocsk"]["absolute"] == 0.05
    data = _frame(_point("low", no_csk=0.30), _point("near", no_csk=0.36), _point("default", no_csk=0.72))
    table = readings_table([data])
    s = _sentence(claim_sentences(table, cfg), "tension: no_CSK/hybrid")
    assert "paper 0.34" in s and "+/-0.05" in s
    within, outside = _between(s, "Within it:", "Outside it:"), _between(s, "Outside it:", "Closest:")
    assert "low (0.3)" in within and "near (0.36)" in within and "default" not in within
    assert "default (0.72)" in outside
    assert "Closest: 0.36 (near" in s  # |0.36 - 0.34| < |0.30 - 0.34|
    lowest = table.loc[table.reading != "paper", "tension: no_CSK/hybrid"].min()
    assert f"lowest any reading reaches: {lowest:.3g} (low)" in s
    # a tighter tolerance in the config moves a reading out
    tight = validate_config({"validation": {"tolerances": {"ko_susp_tens_nocsk": {"absolute": 0.03, "reason": "t"}}}})
    s = _sentence(claim_sentences(table, tight), "tension: no_CSK/hybrid")
    assert "low" not in _between(s, "Within it:", "Outside it:") and "+/-0.03" in s


def test_ratio_claims_say_when_a_case_was_not_run(cfg):
    sentences = claim_sentences(readings_table([pd.read_csv(DATA)]), cfg)
    assert len(sentences) == 7
    assert "none can be compared" in _sentence(sentences, "compression: no_CSK/hybrid")
    s = _sentence(sentences, "tension: no_CSK/hybrid")
    assert "lowest any reading reaches: 0.706 (axis_along_diameter)" in s
    assert "mt_single_beam" in _between(s, "Not compared", "\n")


# ---------------------------------------------------------------------------- the picture
def _network_vtu(path, forces_pN=(100.0, -20.0, 0.0), drop_force=False, af_end_dx_um=-0.5):
    """Three lines (AF, MT, IF) on five nodes, the AF's end displaced by af_end_dx_um in x."""
    x = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, 4], [4, 4, 4]], float)
    u = np.zeros_like(x)
    u[1] = [af_end_dx_um, 0.0, 0.0]
    cell_data = {"region": [np.array([4, 7, 6], np.int32)]}
    if not drop_force:
        cell_data["force_pN"] = [np.asarray(forces_pN, float)]
    meshio.write(path, meshio.Mesh(x, [("line", np.array([[0, 1], [0, 2], [3, 4]]))],
                                   point_data={"displacement_um": u}, cell_data=cell_data), file_format="vtu")
    return path


def _tinted_pixels(png, x_from, x_to):
    """(reddish, bluish) pixel counts in the columns x_from..x_to (fractions of the width)."""
    from matplotlib.image import imread

    im = imread(png)[..., :3]
    w = im.shape[1]
    part = im[:, int(x_from * w):int(x_to * w)]
    r, b = part[..., 0], part[..., 2]
    return int(np.sum(r - b > 0.15)), int(np.sum(b - r > 0.15))


def test_network_picture_colours_the_prestressed_lines_by_force_sign(tmp_path):
    png = render_prestressed_network(_network_vtu(tmp_path / "p.vtu"), tmp_path / "p.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    red, blue = _tinted_pixels(png, 0.46, 0.84)  # the right panel, left of the colour bar
    assert red > 20 and blue > 20
    # all in tension: no blue on the right, while the left keeps the MT's family blue
    tension = render_prestressed_network(_network_vtu(tmp_path / "t.vtu", (100.0, 20.0, 5.0)), tmp_path / "t.png")
    red, blue = _tinted_pixels(tension, 0.46, 0.84)
    assert red > 20 and blue == 0
    assert _tinted_pixels(tension, 0.0, 0.44)[1] > 20
    compression = render_prestressed_network(_network_vtu(tmp_path / "c.vtu", (-100.0, -20.0, -5.0)),
                                             tmp_path / "c.png")
    red, blue = _tinted_pixels(compression, 0.46, 0.84)
    assert blue > 20 and red == 0


def test_network_picture_draws_the_undeformed_left_and_the_displaced_right(tmp_path):
    from matplotlib.image import imread

    still = imread(render_prestressed_network(_network_vtu(tmp_path / "a.vtu", af_end_dx_um=0.0), tmp_path / "a.png"))
    moved = imread(render_prestressed_network(_network_vtu(tmp_path / "b.vtu", af_end_dx_um=-3.0), tmp_path / "b.png"))
    h, w = still.shape[:2]
    body = slice(int(0.15 * h), int(0.9 * h))  # below the titles, above the legend
    left, right = slice(0, int(0.44 * w)), slice(int(0.46 * w), int(0.84 * w))
    np.testing.assert_array_equal(still[body, left], moved[body, left])
    tinted = lambda im: np.abs(im[body, right, 0] - im[body, right, 2]) > 0.15  # noqa: E731  (force colours)
    assert np.sum(tinted(still) != tinted(moved)) > 20


def test_network_lines_are_the_cytoskeleton_lines_and_need_a_force(tmp_path):
    cells = read_vtu(_network_vtu(tmp_path / "p.vtu"))
    conn, region, force = network_lines(cells)
    assert conn.tolist() == [[0, 1], [0, 2], [3, 4]] and region.tolist() == [4, 7, 6]
    np.testing.assert_allclose(force, [100.0, -20.0, 0.0])
    np.testing.assert_allclose(cells.positions(True)[conn[0]], [[0, 0, 0], [3.5, 0, 0]])
    with pytest.raises(ValueError, match="force_pN"):
        render_prestressed_network(_network_vtu(tmp_path / "n.vtu", drop_force=True), tmp_path / "n.png")


# ---------------------------------------------------------------------------- the section
def test_section_reads_the_readings_studies_and_draws_the_main_networks(tmp_path, cfg):
    study = tmp_path / "studies" / "readings_tension"
    study.mkdir(parents=True)
    pd.read_csv(DATA).to_csv(study / "study_summary.csv", index=False)
    run = tmp_path / "runs" / "suspended" / "tension" / "hybrid"
    run.mkdir(parents=True)
    _network_vtu(run / "prestressed.vtu")
    out = tmp_path / "report"
    (out / "figures").mkdir(parents=True)
    page, warnings = readings_section(cfg, tmp_path, out)
    assert warnings == []
    assert page.startswith("<h2 id='readings'>The cytoskeleton readings</h2>")
    assert "Not run yet: readings_compression" in page
    assert page.count("<li>") == 7 and "axis_along_diameter" in page
    assert (out / "figures" / "network_suspended_tension.png").stat().st_size > 1000
    assert "figures/network_suspended_tension.png" in page
    assert "network_suspended_compression" not in page  # no such run in the tree
    # a picture that cannot be drawn becomes a warning
    _network_vtu(run / "prestressed.vtu", drop_force=True)
    page, warnings = readings_section(cfg, tmp_path, out)
    assert len(warnings) == 1 and "force_pN" in warnings[0] and "<table>" in page


def test_report_has_the_section_after_the_knockouts(tmp_path):
    from endopipe.results.report import build_report
    from endopipe.results.validation import validate

    from test_validation import _write_tree

    tree = _write_tree(tmp_path)
    cfg = validate_config({"validation": {"required": ["consistency_all_runs_converged"]},
                           "studies": {"readings": {"description": "r", "runs": ["suspended/tension/hybrid"],
                                                    "points": {"default": {}}}}})
    validate(cfg, tree / "summary.csv", tree / "run_status.csv", tree / "runs").to_csv(tree / "validation.csv",
                                                                                       index=False)
    (tree / "studies" / "readings").mkdir(parents=True)
    pd.read_csv(DATA).to_csv(tree / "studies" / "readings" / "study_summary.csv", index=False)
    page = build_report(cfg, tree, tree / "report", experimental_dir=tree / "experimental").read_text()
    assert re.search(r"id='knockouts'.*id='readings'.*id='strains'", page, re.S)
    assert "lowest any reading reaches: 0.706 (axis_along_diameter)" in page


def test_the_supports_sentence_sets_the_default_plates_beside_each_support_reading():
    cfg = validate_config({})
    frame = _frame(_point("default", case="compression", no_csk=0.76, force_pN=33600.0)
                   + _point("frictionless_pole_pinned", case="compression", no_csk=0.81, force_pN=31970.0)
                   + _point("held_plates_pole_free", case="compression", hybrid_failed=True))
    sentence = _sentence(claim_sentences(readings_table([frame]), cfg), "The plates in compression")
    assert sentence.startswith("The plates in compression: the default (bonded plates, pole free) gives 33.6 nN, "
                               "nucleus eps1 0.25")
    assert "frictionless_pole_pinned: 31.97 nN" in sentence and "no_CSK/hybrid 0.81" in sentence
    assert "held_plates_pole_free: the hybrid failed (compression/hybrid)" in sentence
    assert "frictionless_pole_free" not in sentence  # not run: not named
