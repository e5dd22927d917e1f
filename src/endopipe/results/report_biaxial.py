"""The report's section "Beyond the paper: biaxial stretch": the flat and dome cells on a
stretched substrate (the paper's discussion: "biaxial tension (in circumferential and axial
directions) should be preferred in the future"), and the two published claims tested on it
(`endopipe.results.biaxial_claims`).

Pieces: the verdicts in one sentence each (from validation.csv's `claim_*` rows); the substrate
traction (x force across the bottom face's mid-line / the cut's length, pN/um) against the
substrate strain of every main biaxial run; a table of the main runs; the nucleus strain
pictures of the stretched cell beside the compressed one (the compression-as-stretch study's
first point, hybrid); the equivalence table and the modulus table, both also written as CSV
beside the page.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from endopipe.atomic import write_csv, write_figure
from endopipe.config.studies import expand_studies
from endopipe.names import VARIANTS
from endopipe.results import biaxial_claims
from endopipe.results.html_parts import escape_html, figure_html, table_html, try_render
from endopipe.results.pictures.nucleus import render_nucleus_strain
from endopipe.results.report_figures import VARIANT_COLOURS
from endopipe.results.validation import main_curve

#: Quantities of the main biaxial runs' table.
RUN_QUANTITIES = ("substrate_traction_x_pN_per_um", "substrate_traction_y_pN_per_um", "nucleus_max_eps1",
                  "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01", "cytoplasm_shear_strain_p99",
                  "cell_volume_change", "AF_max_force_pN", "AF_slack_count", "IF_max_force_pN", "IF_slack_count",
                  "MT_max_axial_force_pN")


def biaxial_section(cfg: dict, results: Path, out: Path, summary: pd.DataFrame,
                    validation: pd.DataFrame) -> tuple[str, list[str]]:
    """The section's HTML and the pictures it could not draw."""
    parts = ["<h2 id='biaxial'>Beyond the paper: biaxial stretch</h2>",
             "<p>The paper's discussion: \"compression (in radial direction) represents an approximate equivalent of "
             "biaxial tension. However, this holds accurately only for homogeneous, isotropic, and incompressible "
             "materials\", and \"biaxial tension (in circumferential and axial directions) should be preferred in the "
             "future\". The flat and dome cells are bonded to a substrate stretched in plane (the top free), "
             "7% equibiaxially by default (Meza et al. 2019, a healthy coronary artery).</p>"]
    equivalence = _claim_table(cfg, results, "compression_as_stretch_study", biaxial_claims.equivalence_table)
    moduli = _claim_table(cfg, results, "modulus_insensitivity_study", biaxial_claims.modulus_table)
    parts.append(_sentences_html(cfg, equivalence[1], moduli[1]))
    parts.append(_verdicts_html(validation))
    warnings: list[str] = []
    runs = summary[summary.case == "biaxial"]
    if runs.empty:
        parts.append("<p>No biaxial run in this config (<code>cases.flat.biaxial</code>, "
                     "<code>cases.dome.biaxial</code>).</p>")
    else:
        png = out / "figures" / "biaxial_traction.png"
        _traction_figure(results, runs, png)
        parts.append(figure_html(png.relative_to(out).as_posix(), "substrate traction against substrate strain"))
        parts.append(table_html(_runs_table(runs)))
    parts += _equivalence_html(cfg, results, out, *equivalence, warnings)
    parts += _modulus_html(out, *moduli)
    return "".join(parts), warnings


def _sentences_html(cfg: dict, equivalence: pd.DataFrame | None, moduli: pd.DataFrame | None) -> str:
    """Each claim's verdict in one sentence (from its study's table; '' for a study not run)."""
    sentences = []
    if equivalence is not None:
        sentences.append(biaxial_claims.equivalence_sentence(equivalence,
                                                             cfg["validation"]["equivalence_relative_tolerance"]))
    if moduli is not None:
        sentences.append(biaxial_claims.modulus_sentence(moduli, cfg["validation"]["modulus_relative_tolerance"]))
    return "".join(f"<p class='verdict'><b>{escape_html(s)}</b></p>" for s in sentences if s)


def _verdicts_html(validation: pd.DataFrame) -> str:
    rows = validation[validation["id"].astype(str).str.startswith("claim_")]
    if rows.empty:
        return ""
    items = []
    for r in rows.itertuples():
        ours = pd.to_numeric(pd.Series([r.ours]), errors="coerce").iloc[0]
        shown = f"{ours:.1%}" if pd.notna(ours) else "n/a"
        items.append(f"<li><b>{escape_html(r.id)}</b>: {escape_html(r.verdict)} (ours {shown}; "
                     f"{escape_html(r.tolerance_rule)}). {escape_html(r.note)}</li>")
    return "<p>The verdicts (results/validation.csv):</p><ul>" + "".join(items) + "</ul>"


def _traction_figure(results: Path, runs: pd.DataFrame, png: Path) -> None:
    """Substrate traction in x (pN/um) against the substrate strain, per model and variant."""
    from matplotlib.figure import Figure

    models = list(dict.fromkeys(runs["model"]))
    fig = Figure(figsize=(4.2 * len(models), 3.6), dpi=100, layout="constrained")
    for i, model in enumerate(models):
        ax = fig.add_subplot(1, len(models), i + 1)
        of_model = runs[runs.model == model]
        for variant in [v for v in VARIANTS if (of_model.variant == v).any()]:
            cut = of_model[(of_model.variant == variant) & (of_model.quantity == "substrate_cut_length_x_um")]
            curve = main_curve(results / "runs" / model / "biaxial" / variant)
            if curve is None or cut.empty:
                continue
            ax.plot(curve["deformation_1"], curve["force_pN"] / float(cut["value"].iloc[0]) / 1e3, marker=".",
                    color=VARIANT_COLOURS[variant], label=variant)
        ax.set_xlabel("substrate strain in x (stretch_x)")
        ax.set_ylabel("substrate traction in x (nN/um)")
        ax.set_title(f"{model} biaxial")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    write_figure(fig, png)


def _runs_table(runs: pd.DataFrame) -> pd.DataFrame:
    shown = runs[runs.quantity.isin(RUN_QUANTITIES)]
    table = shown.pivot_table(index=["model", "variant"], columns="quantity", values="value", aggfunc="first")
    order = [v for v in VARIANTS if v in set(table.index.get_level_values("variant"))]
    table = table.reindex(columns=[q for q in RUN_QUANTITIES if q in table.columns])
    table = table.reset_index()
    table["variant"] = pd.Categorical(table["variant"], order, ordered=True)
    return table.sort_values(["model", "variant"]).astype({"variant": str})


def _claim_table(cfg: dict, results: Path, key: str, tabulate) -> tuple[str, pd.DataFrame | None]:
    """(the study named by validation.<key>, its claim table by `tabulate`, or None when it has
    not run)."""
    name = cfg["validation"][key]
    summary = biaxial_claims.read_study_summary(results / "studies" / name / "study_summary.csv" if name else None)
    return name, (tabulate(summary) if summary is not None else None)


def _point_run_dir(cfg: dict, results: Path, study: str, point: str, case: str) -> Path | None:
    """The run folder of flat/<case>/hybrid of one study point (its tree may be shared)."""
    for p in expand_studies(cfg):
        if p.study == study and p.name == point:
            return results / Path(p.root).relative_to(p.results_root) / "runs" / "flat" / case / "hybrid"
    return None


def _equivalence_html(cfg: dict, results: Path, out: Path, name: str, table: pd.DataFrame | None,
                      warnings: list[str]) -> list[str]:
    head = "<h3>Compression as stretch</h3>"
    if table is None:
        return [head, "<p>Not run in this config (<code>validation.compression_as_stretch_study</code>).</p>"]
    write_csv(out / "biaxial_equivalence.csv", table)
    parts = [head, f"<p>Study {escape_html(name)}: each flat biaxial run beside the flat compression to "
             "1 - 1/(lambda_x lambda_y), the thickness strain the same stretch gives an incompressible solid "
             "(for a homogeneous incompressible slab with sliding faces the two are one deformation). "
             "relative_difference = (compression - biaxial) / |biaxial|; the table is biaxial_equivalence.csv "
             "beside this page.</p>"]
    if not table.empty:
        point = table["point"].iloc[0]
        figures = []
        for case in ("biaxial", "compression"):
            run = _point_run_dir(cfg, results, name, point, case)
            for field, label, quantity in (("eps1_log_max", "eps1", "nucleus_max_eps1"),
                                           ("eps3_log_min", "eps3", "nucleus_min_eps3")):
                png = out / "figures" / f"equivalence_{case}_{label}.png"
                err = try_render(render_nucleus_strain, run / "final.vtu", field, png,
                                 title=f"flat {case} hybrid ({point}): nucleus {label}",
                                 clim=_common_limits(table, point, quantity)) if run else "no such point"
                if err:
                    warnings.append(f"nucleus {label} of {name}/{point} flat/{case}: {err}")
                else:
                    figures.append(figure_html(png.relative_to(out).as_posix(), f"flat {case}: nucleus {label}"))
        parts.append("<div class='grid'>" + "".join(figures) + "</div>")
        parts.append("<div class='scroll'>" + table_html(table.drop(columns=["biaxial_stretch_y"])) + "</div>")
    return parts


def _common_limits(table: pd.DataFrame, point: str, quantity: str) -> tuple[float, float] | None:
    """One colour range for the stretched and the compressed hybrid: from 0 to the larger peak."""
    rows = table[(table.point == point) & (table.variant == "hybrid") & (table.quantity == quantity)]
    if rows.empty:
        return None
    values = [float(rows["biaxial"].iloc[0]), float(rows["compression"].iloc[0]), 0.0]
    return min(values), max(values)


def _modulus_html(out: Path, name: str, table: pd.DataFrame | None) -> list[str]:
    head = "<h3>Modulus insensitivity under a prescribed stretch</h3>"
    if table is None:
        return [head, "<p>Not run in this config (<code>validation.modulus_insensitivity_study</code>).</p>"]
    write_csv(out / "modulus_insensitivity.csv", table)
    return [head, f"<p>Study {escape_html(name)} (EURASIP J. Adv. Signal Process. 2010, 616091: the deformation of a "
            "cell on a stretched substrate hardly depends on the absolute modulus but on the nucleus/cytoplasm "
            "ratio): each quantity's change from the default point; the table is modulus_insensitivity.csv beside "
            "this page.</p>", "<div class='scroll'>" + table_html(table) + "</div>"]
