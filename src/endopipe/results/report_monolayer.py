"""The report's section "The monolayer": the paper's cells joined into an endothelium (its
conclusion: "the model can be expanded to a cell population in the endothelium layer").

Pieces: what was built (cells, junction reading, substrate, loads); the `monolayer_*` rows of
validation.csv; a table of every monolayer run (centre-cell nucleus strain, junction tractions,
the substrate's force against the applied one); for the shear's intact cells (else the first
converged monolayer run) the per-cell and per-junction tables, copied as CSV beside the page, and
three pictures (cells by nucleus eps1, junctions by normal traction, the deformed apical faces).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe.results.html_parts import escape_html, figure_html, table_html, try_render

RUN_QUANTITIES = ("centre_cell_nucleus_max_eps1", "centre_cell_nucleus_eps1_p99", "nucleus_max_eps1",
                  "junction_normal_traction_peak_Pa", "junction_shear_traction_peak_Pa", "junction_force_max_pN",
                  "junction_vertex_to_midedge_traction_ratio", "applied_shear_force_pN", "substrate_shear_force_pN",
                  "substrate_force_x_pN", "newton_iterations")
JUNCTION_COLUMNS = ("edge", "cell_a", "cell_b", "area_um2", "normal_traction_mean_Pa", "normal_traction_peak_Pa",
                    "shear_traction_mean_Pa", "shear_traction_peak_Pa", "normal_force_pN", "force_magnitude_pN",
                    "vertex_traction_mean_Pa", "midedge_traction_mean_Pa")


def _showcase_run(summary: pd.DataFrame, status: pd.DataFrame) -> tuple[str, str] | None:
    """(case, variant) of the run whose tables and pictures are shown."""
    done = status[(status.model == "monolayer") & (status.status == "converged")]
    pairs = [(r.case, r.variant) for r in done.itertuples()]
    for wanted in (("shear", "hybrid"), ("shear", "no_CSK")):
        if wanted in pairs:
            return wanted
    return pairs[0] if pairs else None


def infinite_layer_html(study: str, summary: pd.DataFrame) -> str:
    """The table of the periodic cell against the patches' centre cells and the isolated cell."""
    from endopipe.results.periodic_comparison import WITHIN, boundary_comparison

    table = boundary_comparison(summary)
    if table.empty:
        return ""
    return (f"<h3>The infinite layer</h3><p>Study <code>{escape_html(study)}</code>: the periodic cell (the interior "
            "of a confluent layer) beside the centre cells of the 7- and 19-cell patches and the isolated flat cell "
            "under the same load. <code>*_vs_periodic</code>: the relative difference; <code>rings_within_5pct</code>: "
            f"the fewest rings whose patch centre is within {WITHIN:.0%} of the periodic cell and stays so with more "
            "('&gt; 2': neither patch is).</p>" + table_html(table))


def monolayer_section(cfg: dict, results: Path, out: Path, summary: pd.DataFrame, status: pd.DataFrame,
                      validation: pd.DataFrame) -> tuple[str, list[str]]:
    """The section's HTML and the pictures it could not draw ('' without a monolayer)."""
    if "monolayer" not in cfg["models"]:
        return "", []
    mono = cfg["geometry"]["monolayer"]
    n_cells = 1 + 3 * int(mono["rings"]) * (int(mono["rings"]) + 1)
    if mono["boundary"] == "periodic":
        cells = (f"One periodic {escape_html(mono['cell_shape'])} cell, its opposite lateral faces tied by the lattice "
                 "translations (u(X + a) = u(X) + (F - I) a, F the substrate stretch): the interior of a confluent "
                 "endothelium")
    else:
        cells = (f"{n_cells} {escape_html(mono['cell_shape'])} cells ({int(mono['rings'])} ring(s) round a centre "
                 "cell, the outer faces free: the border of a wound)")
    parts = ["<h2 id='monolayer'>The monolayer</h2>",
             f"<p>{cells} on the hexagonal lattice, elongation {float(mono['elongation']):g} along the flow (x), each with "
             f"the paper's nucleus, membrane and prestressed cytoskeleton; junctions <code>{escape_html(mono['junction'])}"
             "</code> (tied: the faces share their nodes; springs: a cohesive layer, materials.junction). The paper's "
             "focal adhesions sit at the hexagon's corners, so in a tied monolayer three cells' focal adhesions share "
             "each vertex node: the actin prestress of neighbours meets there, and the junction tractions of the "
             "intact cells peak at the vertices by construction. The continuum-only runs (no_CSK) show the "
             "junctions without it.</p>"]
    rows = validation[validation["id"].astype(str).str.startswith("monolayer_")]
    if len(rows):
        parts.append(table_html(rows[["id", "variant", "ours", "tolerance_rule", "verdict", "note"]]))
    runs = summary[(summary.model == "monolayer") & summary.quantity.isin(RUN_QUANTITIES)]
    if runs.empty:
        parts.append("<p>No converged monolayer run.</p>")
        return "".join(parts), []
    table = runs.pivot_table(index=["case", "variant"], columns="quantity", values="value", aggfunc="first")
    parts.append(table_html(table.reindex(columns=[q for q in RUN_QUANTITIES if q in table.columns]).reset_index()))
    study = cfg["validation"].get("monolayer_boundary_study") or ""
    study_csv = results / "studies" / study / "study_summary.csv"
    if study and study_csv.exists():
        parts.append(infinite_layer_html(study, pd.read_csv(study_csv)))
    warnings: list[str] = []
    shown = _showcase_run(summary, status)
    if shown is None:
        return "".join(parts), warnings
    case, variant = shown
    run_dir = results / "runs" / "monolayer" / case / variant
    page_dir = out / "monolayer"
    page_dir.mkdir(parents=True, exist_ok=True)
    for name in ("cells.csv", "junctions.csv"):
        if (run_dir / name).exists():
            shutil.copyfile(run_dir / name, page_dir / name)
    parts.append(f"<h3>monolayer/{escape_html(case)}/{escape_html(variant)}</h3>"
                 "<p>Per cell and per junction (<a href='monolayer/cells.csv'>cells.csv</a>, "
                 "<a href='monolayer/junctions.csv'>junctions.csv</a>; tractions in Pa = pN/um^2, positive normal "
                 "traction: the neighbours pull on each other; vertex and mid-edge: the nodes within 15% of the edge's "
                 "length of its ends and of its middle).</p>")
    cells = pd.read_csv(page_dir / "cells.csv") if (page_dir / "cells.csv").exists() else None
    junctions = pd.read_csv(page_dir / "junctions.csv") if (page_dir / "junctions.csv").exists() else None
    if cells is not None:
        parts.append(table_html(cells))
    if junctions is not None:
        parts.append(table_html(junctions.reindex(columns=list(JUNCTION_COLUMNS))))
    mesh_npz = results / "meshes" / "monolayer.npz"
    if cells is None or junctions is None or not mesh_npz.exists():
        warnings.append(f"monolayer pictures: the tables of {run_dir} or {mesh_npz} are missing")
        return "".join(parts), warnings
    with np.load(mesh_npz, allow_pickle=False) as data:
        mesh = {k: data[k] for k in data.files}
    edge = float(cfg["geometry"]["flat"]["edge_um"])
    from endopipe.results.pictures.monolayer import render_cells, render_deformed_top, render_junctions

    pictures = (
        ("monolayer_cells.png", render_cells, (mesh, cells, edge), "nucleus eps1 (peak) per cell"),
        ("monolayer_junctions.png", render_junctions, (mesh, junctions, edge),
         "junctions by mean normal traction (Pa); labels: vertex / mid-edge mean |traction|"),
        ("monolayer_deformed.png", render_deformed_top, (mesh, run_dir / "final.vtu"),
         "the deformed apical faces, coloured by |u| (um)"),
    )
    for name, fn, args, caption in pictures:
        png = out / "figures" / name
        error = try_render(fn, *args, png)
        if error:
            warnings.append(f"{name}: {error}")
        else:
            parts.append(figure_html(png.relative_to(out).as_posix(), caption))
    return "".join(parts), warnings
