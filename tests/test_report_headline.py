"""The top of the report and the final check line: the paper's numbers counted apart from our
checks, the config and its mesh density named, the paper cited; and the study plot's legend
matching its colours.  On a synthetic results tree (no solver needed)."""
import html
import re
import shutil
import subprocess
import sys

import pandas as pd
import pytest
from matplotlib.colors import to_rgba

from endopipe.cli import main
from endopipe.config import dump_config, validate_config
from endopipe.results.report import build_report
from endopipe.results.report_headline import PAPER
from endopipe.results.study_results import study_figure
from endopipe.results.validation import validate

from test_validation import _write_tree

# The synthetic tree at the paper's values: of the 21 rows holding the paper's numbers (20 targets
# and the modulus derived from its f / a), 18 agree, the derived modulus differs (3170 is not
# 3559) and 2 are not computed (no reference area, no convergence study); its 13 checks pass.
# Spoiling 3 paper values and one curve's stiffening below leaves these counts:
PAPER_LINE = "Paper's numbers: 15 of 21 agree (4 differ, 2 not computed)."
CHECKS_LINE = ("Internal checks: 12 of 13 pass (1 differs). Published claims tested beyond the paper: 0 of 4 hold "
               "(4 not computed).")  # the claim rows, counted apart: this tree has no claim study
SPOILT = ("nuc_eps1_susp_tens", "shear_force_flat", "ko_susp_tens_noaf")
SUMMARY_NAME = {"shear_force": "shear_force_pN"}


def _cfg(size_factor=1.0, order=2):
    return validate_config({"mesh": {"size_factor": size_factor, "order": order},
                            "validation": {"required": ["consistency_all_runs_converged"]}})


def _tree(tmp_path, cfg):
    """The synthetic tree with 3 paper numbers 1.5x off and one softening curve, validated."""
    from endopipe.config.targets import paper_targets

    tree = _write_tree(tmp_path)
    summary = pd.read_csv(tree / "summary.csv")
    for t in paper_targets():
        if t["id"] in SPOILT:
            hit = ((summary.model == t["model"]) & (summary.case == t["case"]) & (summary.variant == t["variant"])
                   & (summary.quantity == SUMMARY_NAME.get(t["quantity"], t["quantity"])))
            assert hit.sum() == 1, t["id"]
            summary.loc[hit, "value"] *= 1.5
    summary.to_csv(tree / "summary.csv", index=False)
    curve = tree / "runs" / "suspended" / "tension" / "no_CSK" / "curve.csv"
    c = pd.read_csv(curve)
    c["force_pN"] = 1e3 * c["deformation_1"] ** 0.5  # softens: its stiffening check differs
    c.to_csv(curve, index=False)
    validate(cfg, tree / "summary.csv", tree / "run_status.csv", tree / "runs").to_csv(
        tree / "validation.csv", index=False)
    return tree


def _report(cfg, tree, config_name: str) -> str:
    """The report page of `tree`, whose experimental-data folder holds no curve."""
    return build_report(cfg, tree, tree / "report", experimental_dir=tree / "experimental",
                        config_name=config_name).read_text()


def _text(fragment: str) -> str:
    return " ".join(html.unescape(re.sub(r"<[^>]+>", " ", fragment)).split())


def _top(page: str) -> str:
    """Everything before the first section of the body (the models)."""
    return page.split("<body>", 1)[1].split("<h2 id='models'>", 1)[0]


def _rows(table_html: str) -> list[list[str]]:
    return [[_text(c) for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", tr, re.S)]
            for tr in re.findall(r"<tr[^>]*>(.*?)</tr>", table_html, re.S)]


def test_headline_counts_the_papers_numbers_apart_from_the_checks(tmp_path):
    cfg = _cfg()
    tree = _tree(tmp_path, cfg)
    page = _report(cfg, tree, "config/config.yaml")
    top = _text(_top(page))
    assert PAPER_LINE in top and CHECKS_LINE in top
    assert "every required check agrees" not in top
    assert "Main runs: 10 of 10 converged." in top and "Required checks: 1 of 1 agree." in top
    # the compact table: the paper's 21 numbers only, each with paper, ours, verdict and why
    compact = _top(page).split("id='paper-numbers'", 1)[1].split("</table>", 1)[0]
    rows = _rows(compact)
    assert rows[0] == ["quantity", "paper", "ours", "verdict", "why"]
    assert len(rows) - 1 == 21
    assert not any(r[0].startswith(("stiffening_", "consistency_", "dome_vs_flat")) for r in rows)
    verdicts = [r[3] for r in rows[1:]]
    assert (verdicts.count("agrees"), verdicts.count("differs"), verdicts.count("not computed")) == (15, 4, 2)
    by_id = {r[0].split(":")[0]: r for r in rows[1:]}
    assert by_id["shear_force_flat"][1:4] == ["759 pN", "1138 pN", "differs"]
    assert "G gamma A" in by_id["shear_force_flat"][4]  # the gist of the longer explanation below
    assert "AF prestress collapses" in by_id["ko_susp_tens_noaf"][4]
    assert "no mesh convergence study" in by_id["mesh_refinement"][4]
    # the full table keeps every row, with the verdict next to the id
    full = page.split("id='validation'", 1)[1].split("</table>", 1)[0]
    header, *body = _rows(full)
    assert header.index("verdict") <= 2 and len(body) == 38


def test_headline_names_the_config_and_its_mesh_density(tmp_path):
    coarse = _cfg(size_factor=2.5)
    tree = _tree(tmp_path, coarse)
    page = _report(coarse, tree, "config/config.yaml + config/ci.yaml")
    top = _text(_top(page))
    assert "Config: config/config.yaml + config/ci.yaml" in top
    assert "mesh.size_factor 2.5, order 2" in top and "coarse check mesh" in top
    assert "agreement with the paper's numbers is not expected" in top
    assert top.index("coarse check mesh") < top.index(PAPER_LINE)  # said before the counts, not below
    paper_mesh = _cfg(size_factor=1.0)
    top = _text(_top(_report(paper_mesh, tree, "config/config.yaml")))
    assert "mesh.size_factor 1, order 2" in top and "the paper's mesh density" in top
    assert "coarse" not in top and "not expected" not in top
    linear = _text(_top(_report(_cfg(order=1), tree, "x.yaml")))
    assert "order 1 (linear tetrahedra)" in linear and "not expected" in linear


def test_report_command_names_the_config_given_or_its_file(tmp_path):
    cfg = _cfg(size_factor=2.5)
    tree = _tree(tmp_path, cfg)
    config = tmp_path / "my_config.yaml"
    config.write_text(dump_config(cfg))
    args = ["report", "--config", str(config), "--results", str(tree), "--out-dir", str(tree / "report")]
    assert main(args + ["--config-name", "config/config.yaml + config/ci.yaml"]) == 0
    top = _text(_top((tree / "report" / "index.html").read_text()))
    assert "Config: config/config.yaml + config/ci.yaml" in top
    assert main(args + ["--set", "mesh.order=2"]) == 0  # without a name: the --config file and its overrides
    top = _text(_top((tree / "report" / "index.html").read_text()))
    assert f"Config: {config} --set mesh.order=2" in top


def test_report_command_overlays_the_curves_of_the_experimental_dir_given(tmp_path):
    from test_experimental import TABLE, header_text

    cfg = _cfg()
    tree = _tree(tmp_path, cfg)
    config = tmp_path / "my_config.yaml"
    config.write_text(dump_config(cfg))
    args = ["report", "--config", str(config), "--results", str(tree), "--out-dir", str(tree / "report")]
    empty = tmp_path / "no_curves"
    assert main(args + ["--experimental-dir", str(empty)]) == 0
    page = _text((tree / "report" / "index.html").read_text())
    assert f"and {empty.as_posix()}/ holds none, so no curve is overlaid" in page
    curves = tmp_path / "curves"
    curves.mkdir()
    (curves / "synthetic.csv").write_text(header_text() + TABLE)
    assert main(args + ["--experimental-dir", str(curves)]) == 0
    page = _text((tree / "report" / "index.html").read_text())
    assert "Experimental curves used: synthetic (SYNTHETIC TEST CURVE" in page and "holds none" not in page
    assert "suspended/compression: experiment synthetic: RMS relative error" in page


def test_the_prestressed_state_names_the_configs_prestrain(tmp_path):
    tree = _tree(tmp_path, _cfg())
    summary = pd.read_csv(tree / "summary.csv")
    row = {"model": "suspended", "case": "compression", "variant": "hybrid",
           "quantity": "prestress_cell_height_change_um", "value": -0.1, "unit": "um"}
    pd.concat([summary, pd.DataFrame([row])], ignore_index=True).to_csv(tree / "summary.csv", index=False)
    assert "a stress-free strain of -0.24)" in _text(_report(_cfg(), tree, "c.yaml"))
    softer = validate_config({"materials": {"actin_filament": {"prestrain": -0.16}}})
    assert "a stress-free strain of -0.16 (AF) and -0.24 (AB))" in _text(_report(softer, tree, "c.yaml"))


def test_the_report_opens_with_the_papers_citation(tmp_path):
    cfg = _cfg()
    tree = _tree(tmp_path, cfg)
    top = _text(_top(_report(cfg, tree, "c.yaml")))
    assert PAPER["title"] == "Finite Element Simulations of Mechanical Behaviour of Endothelial Cells"
    assert top.startswith(f"endopipe report Reproduces: Jakka V. V. S. V., Bursa J. {PAPER['title']} "
                          "(Research Article). BioMed Research International 2021, article 8847372, "
                          "doi:10.1155/2021/8847372")


def test_the_citation_is_the_same_everywhere(repo):
    """README, config/README.md and CITATION.cff give the paper's DOI and article number."""
    import yaml

    for name in ("README.md", "config/README.md"):
        text = (repo / name).read_text()
        assert "doi:10.1155/2021/8847372" in text and "8847372" in text and "Jakka" in text, name
    cff = yaml.safe_load((repo / "CITATION.cff").read_text())
    ref = cff["references"][0]
    assert ref["doi"] == PAPER["doi"] and ref["title"] == PAPER["title"] and ref["year"] == int(PAPER["year"])
    assert [a["family-names"] for a in ref["authors"]] == ["Jakka", "Bursa"]


def test_check_line_splits_the_papers_numbers_from_the_checks(tmp_path, capsys):
    cfg = _cfg(size_factor=2.5)
    tree = _tree(tmp_path, cfg)
    config = tmp_path / "c.yaml"
    config.write_text(dump_config(cfg))
    out = tmp_path / "check.txt"
    args = ["check", "--config", str(config), "--validation", str(tree / "validation.csv"),
            "--run-status", str(tree / "run_status.csv"), "--out", str(out)]
    assert main(args) == 0
    line = (f"check passed. Main runs: 10 of 10 converged. {PAPER_LINE} {CHECKS_LINE} Required checks: 1 of 1 agree.")
    assert line in capsys.readouterr().out and line in out.read_text()
    assert "coarse check mesh" in out.read_text().splitlines()[1]
    # a failed run: the check fails, and still says the split
    status = pd.read_csv(tree / "run_status.csv")
    status.loc[0, "status"] = "failed"
    status.to_csv(tree / "run_status.csv", index=False)
    assert main(args) == 1 and not out.exists()
    assert "Main runs: 9 of 10 converged. " + PAPER_LINE in capsys.readouterr().err


def test_study_plot_legend_names_each_panels_colours():
    """A tension-only panel (secant_modulus) draws the tension run in the colour the legend gives
    the tension run, not in the first colour of the cycle (which the legend gave compression)."""
    cfg = validate_config({"studies": {"s": {"runs": ["suspended/compression/hybrid", "suspended/tension/hybrid"],
                                             "sweep": {"key": "materials.actin_filament.prestrain",
                                                       "values": [0.0, -0.24]}}}})
    rows = []
    for point, x in (("prestrain_0.0", 0.0), ("prestrain_-0.24", -0.24)):
        rows += [(point, x, "suspended", "compression", "hybrid", "reaction_force_at_max", 1000.0, "pN"),
                 (point, x, "suspended", "tension", "hybrid", "reaction_force_at_max", 5000.0, "pN"),
                 (point, x, "suspended", "tension", "hybrid", "secant_modulus", 3000.0 - 500 * x, "Pa")]
    table = pd.DataFrame(rows, columns=["point", "swept_value", "model", "case", "variant", "quantity", "value",
                                        "unit"])
    fig = study_figure(cfg, "s", table)
    legend = {}
    for leg in list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]:
        for handle, text in zip(leg.legend_handles, leg.get_texts()):
            assert legend.setdefault(text.get_text(), (to_rgba(handle.get_color()), handle.get_marker())) == \
                (to_rgba(handle.get_color()), handle.get_marker())
    assert set(legend) == {"suspended/compression/hybrid", "suspended/tension/hybrid"}
    assert len(set(legend.values())) == 2  # two runs, two styles
    panels = {ax.get_title(): ax for ax in fig.axes}
    assert "secant_modulus (Pa)\nlargest change from the first point 4.0%" in panels
    for ax in panels.values():
        for line in ax.get_lines():
            assert legend[line.get_label()] == (to_rgba(line.get_color()), line.get_marker()), (ax.get_title(),
                                                                                                line.get_label())


@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
def test_the_report_rule_names_the_workflows_config_files(repo):
    res = subprocess.run([sys.executable, "-m", "snakemake", "results/ci/report/index.html", "--configfile",
                          "config/ci.yaml", "--cores", "1", "--dry-run", "--forceall", "--printshellcmds"],
                         cwd=repo, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "--config-name 'config/config.yaml + config/ci.yaml'" in res.stdout


def test_knockout_reasons_name_the_measured_mechanisms_with_their_figures(tmp_path):
    """A knockout row that differs says what its hybrid run measured: the share of the AF
    prestress kept, the FAs' retraction, AFs slack, FAs tied to a plate; the figures are the run's."""
    cfg = _cfg()
    tree = _tree(tmp_path, cfg)
    summary = pd.read_csv(tree / "summary.csv")
    extra = [("prestress_AF_force_fraction", 0.087), ("prestress_fa_displacement_mean_um", 0.834),
             ("AF_slack_count", 17.0), ("fa_bonded_count", 0.0)]
    summary = pd.concat([summary, pd.DataFrame([{"model": "suspended", "case": "tension", "variant": "hybrid",
                                                 "quantity": q, "value": v, "unit": "1"} for q, v in extra])])
    summary.to_csv(tree / "summary.csv", index=False)
    compact = _top(_report(cfg, tree, "c.yaml")).split("id='paper-numbers'", 1)[1].split("</table>", 1)[0]
    why = {r[0].split(":")[0]: r[4] for r in _rows(compact)[1:]}["ko_susp_tens_noaf"]
    assert why == ("the AF prestress collapses (AFs keep 9% of it, FAs retract 0.83 um); 17 AFs slack at the end; "
                   "0 FAs tied to a plate"), why


def test_a_categorical_study_plot_has_points_no_lines_marks_failures_and_keeps_small_changes_small():
    """Readings are categories: points, not lines between them; a failed run is a red cross;
    a dimensionless quantity has no "(1)"; a 1% change does not fill the panel."""
    cfg = validate_config({"studies": {"r": {"runs": ["suspended/tension/hybrid"],
                                             "points": {"default": {}, "mt_single_beam": {"topology.mt_element": "single_beam"},
                                                        "af_36": {"topology.af_pairs": "layers_and_verticals"}}}}})
    rows = []
    for point, value, ok in (("default", 0.20, 1.0), ("mt_single_beam", None, 0.0), ("af_36", 0.202, 1.0)):
        rows.append((point, point, "suspended", "tension", "hybrid", "converged", ok, "1"))
        if value is not None:
            rows.append((point, point, "suspended", "tension", "hybrid", "nucleus_max_eps1", value, "1"))
    table = pd.DataFrame(rows, columns=["point", "swept_value", "model", "case", "variant", "quantity", "value", "unit"])
    fig = study_figure(cfg, "r", table)
    (ax,) = [a for a in fig.axes if a.get_title().startswith("nucleus_max_eps1")]
    assert ax.get_title() == "nucleus_max_eps1\nlargest change from the first point 1.0%"
    data = [line for line in ax.get_lines() if line.get_label() == "suspended/tension/hybrid"]
    assert data and all(line.get_linestyle() == "None" for line in data)
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(crosses) == 1 and crosses[0].get_xdata()[0] == 1  # the mt_single_beam point
    lo, hi = ax.get_ylim()
    assert hi - lo >= 0.1 * 0.202 - 1e-12
