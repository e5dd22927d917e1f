"""The report's sections from the models to the studies, each as HTML: the models and their
cytoskeletons, the prestressed state, the force-deformation curves (with experimental curves
where the experimental-data folder has them), the knockouts, the strain pictures, the full
validation table, mesh convergence, the studies, and the warnings of pictures not drawn.

A section that draws pictures returns (html, warnings): a picture that cannot be drawn is left
out and named in the warnings, so it does not hide the rest of the report.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd

from endopipe.names import VARIANTS
from endopipe.results.experimental import ExperimentalCurveError, validate_experimental_dir
from endopipe.results.html_parts import escape_html, figure_html, table_html, try_render
from endopipe.results.pictures.nucleus import render_nucleus_strain
from endopipe.results.pictures.overview import render_model_overview
from endopipe.results.pictures.section import render_cytoplasm_shear
from endopipe.results.report_figures import curves_figure, knockout_figure
from endopipe.results.validation import AGREES, DIFFERS, NOT_COMPUTED, split_sentences, verdict_split

#: The case whose prestressed state shows a model in the overview.
CASE_OF_OVERVIEW = {"suspended": "compression", "adherent": "compression", "flat": "shear", "dome": "shear"}
CONVERGENCE_QUANTITIES = ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "reaction_force_at_max",
                          "cytoplasm_max_shear_strain", "shear_force_pN", "secant_modulus")
# the verdict next to the id, the wide text columns last, so the verdict shows on a narrow screen
VALIDATION_COLUMNS = ["id", "verdict", "ours", "paper_value", "paper_plus_minus", "unit", "relative_difference",
                      "kind", "model", "case", "variant", "quantity", "required", "tolerance_rule", "note"]


def model_diameter_um(cfg: dict, model: str) -> float:
    """The model cell's size that experimental forces are normalised to (F_N = F (D/D_exp)^2)."""
    g = cfg["geometry"]
    if model == "suspended":
        return g["suspended"]["cell_diameter_um"]
    if model == "adherent":
        return g["adherent"]["base_diameter_um"]
    return 2.0 * g["flat"]["edge_um"]


# ---------------------------------------------------------------------------- the models
def models_section(cfg: dict, results: Path, out: Path) -> tuple[str, list[str]]:
    """Each model's cytoskeleton and overview picture, then the counts and mesh-quality tables."""
    parts, warnings = ["<h2 id='models'>The models and their cytoskeletons</h2><div class='grid'>"], []
    for model in cfg["models"]:
        figures, model_warnings = _model_figures(model, results, out)
        parts += figures
        warnings += model_warnings
    parts.append("</div>")
    for name, title in (("topology/counts.csv", "Cytoskeleton counts, ours beside the paper's"),
                        ("meshes/quality.csv", "Meshes and element quality")):
        if (results / name).exists():
            parts.append(f"<h3>{escape_html(title)}</h3>{table_html(pd.read_csv(results / name))}")
    return "".join(parts), warnings


def _model_figures(model: str, results: Path, out: Path) -> tuple[list[str], list[str]]:
    """The topology picture (copied) and the overview of the prestressed state, where they exist."""
    figures, warnings = [], []
    png = results / "topology" / f"{model}.png"
    if png.exists():
        shutil.copyfile(png, out / "figures" / f"topology_{model}.png")
        figures.append(figure_html(f"figures/topology_{model}.png",
                                   f"{model}: cytoskeleton (topology section of the config)"))
    pre = results / "runs" / model / CASE_OF_OVERVIEW.get(model, "compression") / "hybrid" / "prestressed.vtu"
    if pre.exists():
        err = try_render(render_model_overview, pre, out / "figures" / f"overview_{model}.png")
        if err:
            warnings.append(f"overview of {model}: {err}")
        else:
            figures.append(figure_html(f"figures/overview_{model}.png",
                                       f"{model}: cell, nucleus and cytoskeleton (undeformed)"))
    return figures, warnings


# ---------------------------------------------------------------------------- the prestressed state
def prestress_section(cfg: dict, summary: pd.DataFrame) -> str:
    """The prestress_* quantities of the hybrid runs, one row per run ('' if none)."""
    pre = summary[summary.quantity.str.startswith("prestress_") & (summary.variant == "hybrid")]
    if not len(pre):
        return ""
    wide = pre.pivot_table(index=["model", "case"], columns="quantity", values="value").reset_index()
    return ("<h2 id='prestress'>The prestressed state</h2><p>What the AF/AB prestrain alone does to each "
            "cell, before any load (the paper does not report it): FA displacements, change of cell height "
            "and volume, and the AF/AB strain left after equilibrium (engineering strain against the meshed "
            f"length; the prestrain is a stress-free strain of {_prestrain_text(cfg)}).</p>" + table_html(wide))


def _prestrain_text(cfg: dict) -> str:
    """The AF prestrain of the config (and the AB one, where it differs)."""
    af = cfg["materials"]["actin_filament"]["prestrain"]
    ab = cfg["materials"]["actin_bundle"]["prestrain"]
    return f"{af:g}" if ab == af else f"{af:g} (AF) and {ab:g} (AB)"


# ---------------------------------------------------------------------------- the curves
def curves_section(cfg: dict, results: Path, out: Path, summary: pd.DataFrame, status: pd.DataFrame,
                   experimental_dir) -> tuple[str, list[str]]:
    """A force-deformation plot per (model, case) with every knockout run and the experimental
    curves of `experimental_dir` (scored against the hybrid), and what is missing."""
    warnings = []
    try:
        experimental = validate_experimental_dir(experimental_dir)
    except ExperimentalCurveError as exc:
        experimental = []
        warnings.append(f"experimental curves not used: {exc}")
    parts, curve_notes = ["<h2 id='curves'>Force-deformation curves</h2><div class='grid'>"], []
    for model, case in summary[["model", "case"]].drop_duplicates().itertuples(index=False):
        ran = status[(status.model == model) & (status.case == case)]
        variants = [v for v in VARIANTS if (ran.variant == v).any()]
        png = out / "figures" / f"curve_{model}_{case}.png"
        notes = curves_figure(results, model, case, variants, experimental, png, model_diameter_um(cfg, model))
        curve_notes += [f"{model}/{case}: {n}" for n in notes]
        parts.append(figure_html(png.relative_to(out).as_posix(), f"{model} {case}"))
    parts.append("</div>")
    parts.append(_experimental_note(experimental, experimental_dir))
    if curve_notes:
        parts.append("<ul class='note'>" + "".join(f"<li>{escape_html(n)}</li>" for n in curve_notes) + "</ul>")
    return "".join(parts), warnings


def _experimental_note(experimental: list, experimental_dir) -> str:
    """The experimental curves used, and the paper's that are missing."""
    used = ""
    if experimental:
        used = ("<p>Experimental curves used: " + ", ".join(escape_html(f"{c.name} ({c.provenance.get('source')}, "
                                                                        f"{c.provenance.get('figure')})")
                                                            for c in experimental) + ".</p>")
    folder = escape_html(Path(experimental_dir).as_posix())
    return (used + "<p><b>Missing experimental curves.</b> The experimental force-deformation curves of the paper's "
            "Figures 6-8 (Caille et al. 2002; Ghaffari et al. 2017; Deguchi et al. 2007) and the experimental "
            "cell diameters D_exp of its normalisation F_N = F (D/D_exp)^2 are not available to us"
            + ("" if experimental else f", and {folder}/ holds none, so no curve is overlaid")
            + ". Add digitised curves as described in data/experimental/README.md; they are then normalised, "
            "overlaid and scored here.</p>")


# ---------------------------------------------------------------------------- knockouts and strains
def knockouts_section(summary: pd.DataFrame, out: Path) -> str:
    """The knockout bars (paper Figures 15-16) and the table of force ratios to the hybrid."""
    knockout_figure(summary, out / "figures" / "knockouts.png")
    ratios = summary[summary.quantity == "force_ratio_to_hybrid"][["model", "case", "variant", "value"]]
    return ("<h2 id='knockouts'>Knockouts (paper Figures 15-16)</h2>"
            + figure_html("figures/knockouts.png", "knockouts")
            + table_html(ratios.rename(columns={"value": "force_ratio_to_hybrid"})))


def strains_section(results: Path, out: Path, status: pd.DataFrame) -> tuple[str, list[str]]:
    """Nucleus eps1 and eps3 of every converged hybrid run's final state, and the cytoplasm's
    shear strain of the shear runs."""
    parts = ["<h2 id='strains'>Nucleus and cytoplasm strains (final state, hybrid)</h2><div class='grid'>"]
    warnings = []
    for r in status[(status.status == "converged") & (status.variant == "hybrid")].itertuples():
        figures, run_warnings = _strain_pictures(results, out, r.model, r.case)
        parts += figures
        warnings += run_warnings
    parts.append("</div>")
    return "".join(parts), warnings


def _paper_strains(model: str, case: str) -> dict:
    """{quantity: the paper's value} of the strain targets of model/case (hybrid)."""
    from endopipe.config.targets import paper_targets

    return {t["quantity"]: float(t["value"]) for t in paper_targets()
            if (t["model"], t["case"], t["variant"]) == (model, case, "hybrid")
            and t["quantity"] in ("nucleus_max_eps1", "cytoplasm_max_shear_strain")}


def _strain_pictures(results: Path, out: Path, model: str, case: str) -> tuple[list[str], list[str]]:
    """The strain pictures of one hybrid run's final state."""
    final = results / "runs" / model / case / "hybrid" / "final.vtu"
    figures, warnings = [], []
    paper = _paper_strains(model, case)
    for field, label in (("eps1_log_max", "eps1"), ("eps3_log_min", "eps3")):
        png = out / "figures" / f"nucleus_{model}_{case}_{label}.png"
        mark = f" (paper's peak: {paper['nucleus_max_eps1']:g})" if label == "eps1" and "nucleus_max_eps1" in paper else ""
        err = try_render(render_nucleus_strain, final, field, png, title=f"{model} {case} hybrid: nucleus {label}{mark}")
        if err:
            warnings.append(f"nucleus {label} of {model}/{case}: {err}")
        else:
            figures.append(figure_html(png.relative_to(out).as_posix(), f"{model} {case}: nucleus {label}"))
    if case == "shear":
        png = out / "figures" / f"cytoplasm_shear_{model}.png"
        shear = paper.get("cytoplasm_max_shear_strain")
        err = try_render(render_cytoplasm_shear, final, png,
                         title_note=f" (paper's peak: {shear:g})" if shear is not None else "")
        if err:
            warnings.append(f"cytoplasm shear of {model}: {err}")
        else:
            figures.append(figure_html(png.relative_to(out).as_posix(), f"{model} shear: cytoplasm shear strain"))
    return figures, warnings


# ---------------------------------------------------------------------------- tables
def validation_section(cfg: dict, validation: pd.DataFrame, status: pd.DataFrame) -> str:
    """The full table results/validation.csv, under its counts."""
    shown = validation.reindex(columns=VALIDATION_COLUMNS)
    shown["ours"] = pd.to_numeric(shown["ours"], errors="coerce")
    shown["relative_difference"] = pd.to_numeric(shown["relative_difference"], errors="coerce")
    _, paper_line, checks_line, _ = split_sentences(verdict_split(validation, status, cfg["validation"]["required"]))
    counts = validation["verdict"].value_counts().to_dict()
    glance = ", ".join(f"{counts.get(k, 0)} {k}" for k in (AGREES, DIFFERS, NOT_COMPUTED))
    return ("<h2 id='validation'>The paper against ours (results/validation.csv)</h2>"
            f"<p>{escape_html(paper_line)} {escape_html(checks_line)} All {len(validation)} rows: {glance}. "
            "Tolerances and their reasons are in the config (<code>validation.tolerances</code>).</p>"
            "<div class='scroll'>" + table_html(shown, row_class=lambda r: str(r["verdict"]).replace(" ", ""))
            + "</div>")


def convergence_section(cfg: dict, results: Path) -> str:
    """The changes of the mesh convergence study, or that it was not run."""
    conv = cfg["validation"]["mesh_convergence_study"]
    changes_csv = results / "studies" / conv / "changes.csv" if conv else None
    if changes_csv is None or not changes_csv.exists():
        return ("<h2 id='convergence'>Mesh convergence</h2><p>Not run in this config "
                "(<code>validation.mesh_convergence_study</code>).</p>")
    ch = pd.read_csv(changes_csv)
    ch = ch[ch.quantity.isin(list(CONVERGENCE_QUANTITIES))]
    return (f"<h2 id='convergence'>Mesh convergence (study {escape_html(conv)})</h2><p>Change of each quantity when "
            "the element size is halved (paper: nucleus strains changed by 3-4%).</p>" + table_html(ch))


def studies_section(cfg: dict, results: Path, out: Path) -> str:
    """The plot of every enabled study (copied), or that it has not run yet."""
    parts = ["<h2 id='studies'>Studies</h2>"]
    if not cfg.get("studies"):
        parts.append("<p>No study in this config.</p>")
    for name, spec in (cfg.get("studies") or {}).items():
        if not spec.get("enabled", True):
            continue
        plot = results / "studies" / name / "plot.png"
        if plot.exists():
            shutil.copyfile(plot, out / "figures" / f"study_{name}.png")
            parts.append(f"<h3>{escape_html(name)}</h3><p>{escape_html(spec.get('description', ''))}</p>"
                         + figure_html(f"figures/study_{name}.png", name))
        else:
            parts.append(f"<h3>{escape_html(name)}</h3><p>not run yet</p>")
    return "".join(parts)


def warnings_section(warnings: list[str]) -> str:
    """The pictures not drawn and the experimental curves not used ('' if none)."""
    if not warnings:
        return ""
    return "<h2>Warnings</h2><ul>" + "".join(f"<li>{escape_html(w)}</li>" for w in warnings) + "</ul>"
