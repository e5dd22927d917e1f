"""The generated report: results/report/index.html with its figures in results/report/figures/.

One self-contained folder, readable offline (plain HTML, inline CSS, PNG figures beside it).
Sections: the headline (the paper cited; the config and its mesh density; failed runs first; the
paper's numbers counted apart from our checks, in a compact table), the models and their
cytoskeletons, the prestressed state, force-deformation curves per case with the knockouts (and experimental
curves where data/experimental/ has them), knockout bars laid out like the paper's Figures 15-16,
nucleus and cytoplasm strain pictures, the paper-vs-ours table, where we differ and why, mesh
convergence, studies, and provenance (config, versions, commit, per-run wall times).
"""
from __future__ import annotations

import html
import importlib.metadata
import math
import os
import platform
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe import __version__
from endopipe.atomic import write_text
from endopipe.config import dump_config
from endopipe.results.validation import (AGREES, DIFFERS, NOT_COMPUTED, PAPER_KINDS, lookup, main_curve, mesh_density,
                         split_sentences, verdict_split)

VARIANTS = ("hybrid", "no_AF", "no_MT", "no_IF", "no_CSK")
VARIANT_COLOURS = {"hybrid": "#1b1b1b", "no_AF": "#d62728", "no_MT": "#1f77b4", "no_IF": "#2ca02c", "no_CSK": "#9467bd"}
FIGURE_15_16 = (("Fig. 15(a)", "suspended", "compression"), ("Fig. 15(b)", "suspended", "tension"),
                ("Fig. 16", "adherent", "compression"), ("Fig. 16", "flat", "compression"))
PACKAGES = ("numpy", "scipy", "gmsh", "meshio", "pandas", "matplotlib", "snakemake", "pypardiso", "mkl", "jsonschema")
# The reproduced paper as its text gives it: the text opens with the article type and the title
# and names no authors, journal, year or DOI (None: not given, never guessed).
PAPER = {"title": "Finite Element Simulations of Mechanical Behaviour of Endothelial Cells",
         "type": "Research Article", "authors": None, "journal": None, "year": None, "doi": None}
CSS = """
body{font-family:system-ui,sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}
th{background:#f0f0f0}tr.agrees td.verdict{background:#d8f0d8}tr.differs td.verdict{background:#f6d5d5}
tr.notcomputed td.verdict{background:#eee}.fail{background:#fbe3e3;border:1px solid #c33;padding:0.6em}
.ok{background:#e3f5e3;border:1px solid #3a3;padding:0.6em}img{max-width:100%;border:1px solid #ddd;margin:4px 0}
.grid{display:flex;flex-wrap:wrap;gap:8px}.grid figure{margin:0;flex:1 1 45%}figcaption{font-size:0.85em;color:#555}
code,pre{background:#f6f6f6}pre{padding:0.6em;overflow:auto;font-size:0.8em}.note{color:#555;font-size:0.9em}
.warn{background:#fff3d6;border:1px solid #c90;padding:0.6em}.cite{font-size:1.05em;margin:0.3em 0}
.meta{border:1px solid #bbb;padding:0.6em;margin:0.6em 0}.counts{font-size:1.1em}
.scroll{overflow-x:auto;max-width:100%}td.note,td.tolerance_rule,td.why{min-width:16em;font-size:0.95em}
tr.agrees td.verdict,tr.differs td.verdict,tr.notcomputed td.verdict{font-weight:bold}
"""


def _e(text) -> str:
    return html.escape(str(text))


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return ""
    if isinstance(x, (int, np.integer)) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e6):
        return f"{x:.0f}" if isinstance(x, float) else str(x)
    return f"{x:.4g}"


def _table(df: pd.DataFrame, row_class=None) -> str:
    head = "".join(f"<th>{_e(c)}</th>" for c in df.columns)
    body = []
    for _, r in df.iterrows():
        cls = f' class="{row_class(r)}"' if row_class else ""
        cells = "".join(f'<td class="{_e(c)}">{_e(_fmt(r[c]))}</td>' for c in df.columns)
        body.append(f"<tr{cls}>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _img(rel: str, caption: str) -> str:
    return f'<figure><img src="{_e(rel)}" alt="{_e(caption)}"><figcaption>{_e(caption)}</figcaption></figure>'


def _save(fig, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp.png")
    fig.savefig(tmp)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------- figures
def _curve_of(run_dir: Path):
    """(curve rows of the loading step, is_partial) of a run, or (None, False)."""
    curve = main_curve(run_dir)
    if curve is not None:
        return curve, False
    partial = main_curve(run_dir, "curve.partial.csv", min_rows=1)
    return partial, partial is not None


def curves_figure(results: Path, model: str, case: str, variants, experimental, out: Path, model_diameter_um) -> list[str]:
    """Force against deformation for every variant of one (model, case); returns notes."""
    from matplotlib.figure import Figure

    from endopipe.results.experimental import normalised_force_pN, score_curve

    fig = Figure(figsize=(6.4, 4.0), dpi=100, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    notes = []
    hybrid = None
    for v in variants:
        curve, partial = _curve_of(results / "runs" / model / case / v)
        if curve is None:
            notes.append(f"{v}: no curve")
            continue
        ax.plot(curve["deformation_1"], curve["force_pN"] / 1e3, "-" if not partial else ":", marker=".", ms=3,
                color=VARIANT_COLOURS[v], label=v + (" (failed: partial)" if partial else ""))
        if v == "hybrid" and not partial:
            hybrid = curve
    for exp in experimental:
        if (exp.model, exp.case) != (model, case):
            continue
        ax.plot(exp.deformation, normalised_force_pN(exp, model_diameter_um) / 1e3, "s", ms=4, mfc="none",
                color="#ff7f0e", label=f"experiment {exp.name} (normalised)")
        if hybrid is not None:
            s = score_curve(hybrid["deformation_1"].to_numpy(), hybrid["force_pN"].to_numpy(), exp, model_diameter_um)
            notes.append(f"experiment {exp.name}: RMS relative error {s['rms_relative_error']:.3g}, "
                         f"R^2 {s['r_squared']:.3g} over {s['n_points_compared']} points")
    ax.set_xlabel({"compression": "compression (plate travel / initial size)", "tension": "elongation / L0",
                   "shear": "top displacement / height"}[case])
    ax.set_ylabel("reaction force (nN)")
    ax.set_title(f"{model} {case}: every knockout")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, out)
    return notes


def knockout_figure(summary: pd.DataFrame, out: Path) -> None:
    """Reaction force at the maximum deformation per variant, panels as the paper's Figures 15-16."""
    from matplotlib.figure import Figure

    from endopipe.config.targets import paper_targets

    paper = {(t["model"], t["case"], t["variant"]): float(t["value"]) for t in paper_targets()
             if t["quantity"] == "force_ratio_to_hybrid"}
    fig = Figure(figsize=(11, 3.4), dpi=100, layout="constrained")
    for i, (label, model, case) in enumerate(FIGURE_15_16):
        ax = fig.add_subplot(1, 4, i + 1)
        sub = summary[(summary.model == model) & (summary.case == case) & (summary.quantity == "reaction_force_at_max")]
        forces = {r.variant: r.value for r in sub.itertuples()}
        names = [v for v in VARIANTS if v in forces]
        ax.bar(range(len(names)), [forces[v] / 1e3 for v in names], color=[VARIANT_COLOURS[v] for v in names])
        ax.set_xticks(range(len(names)), names, rotation=45, fontsize=8)
        h = forces.get("hybrid")
        for k, v in enumerate(names):
            if h:
                ax.text(k, forces[v] / 1e3, f"{forces[v] / h:.2f}", ha="center", va="bottom", fontsize=7)
            if (model, case, v) in paper and h:
                ax.plot(k, paper[(model, case, v)] * h / 1e3, "k_", ms=18, mew=2)
        ax.set_title(f"{label}: {model} {case}", fontsize=9)
        ax.set_ylabel("force at max deformation (nN)", fontsize=8)
        if not names:
            ax.text(0.5, 0.5, "not run", transform=ax.transAxes, ha="center")
    fig.suptitle("Knockouts: numbers = ratio to hybrid; black dash = the paper's ratio x our hybrid force", fontsize=9)
    _save(fig, out)


def _render(fn, *args, **kwargs) -> str | None:
    try:
        fn(*args, **kwargs)
        return None
    except Exception as exc:  # a picture that cannot be drawn must not hide the rest of the report
        return f"{type(exc).__name__}: {exc}"


# ---------------------------------------------------------------------------- sections
def _provenance(cfg: dict, status: pd.DataFrame) -> str:
    versions = []
    for p in PACKAGES:
        try:
            versions.append((p, importlib.metadata.version(p)))
        except importlib.metadata.PackageNotFoundError:
            pass
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10,
                                cwd=Path(__file__).resolve().parent).stdout.strip() or "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, timeout=10, cwd=Path(__file__).resolve().parent).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit, dirty = "unknown (not a git checkout)", ""
    machine = f"{platform.platform()}, Python {platform.python_version()}, {os.cpu_count()} CPUs"
    rows = pd.DataFrame([("endopipe", __version__), ("git commit", commit + (" (with local changes)" if dirty else "")),
                         ("machine", machine), *versions], columns=["item", "value"])
    total = pd.to_numeric(status.get("wall_time_s"), errors="coerce").sum()
    runs = status.reindex(columns=["model", "case", "variant", "status", "wall_time_s", "newton_iterations", "n_dofs"])
    return (f"<h2 id='provenance'>Provenance</h2>{_table(rows)}"
            f"<h3>Runs</h3><p>{len(status)} runs, {total:.0f} s of solver wall time in all.</p>{_table(runs)}"
            f"<details><summary>The resolved config of this report</summary><pre>{_e(dump_config(cfg))}</pre></details>")


def _differences(cfg: dict, validation: pd.DataFrame, summary: pd.DataFrame) -> str:
    """Explanations of the rows that differ, each with the figures it rests on."""
    items = []
    differs = set(validation[validation.verdict == DIFFERS]["id"])
    flat = cfg["geometry"]["flat"]
    if differs & {"shear_force_flat", "shear_stress_flat"}:
        g = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"]
        gamma = cfg["cases"]["flat"]["shear"]["top_displacement_fraction"]
        area = 1.5 * math.sqrt(3.0) * flat["edge_um"] ** 2
        ours = validation.loc[validation.id == "shear_force_flat", "ours"].astype(float).iloc[0]
        paper = validation.loc[validation.id == "shear_force_flat", "paper_value"].astype(float).iloc[0]
        membrane = cfg["materials"]["membrane"]
        # the six side faces under a rigid top plate, first order in gamma: sum of cos^2 = 3 (taut),
        # 3/4 of it where the membrane wrinkles and carries only the tension diagonal
        k = 2.25 if membrane["wrinkling"] else 3.0
        membrane_share = k * membrane["shear_modulus_Pa"] * membrane["thickness_um"] * gamma * flat["edge_um"]
        rigid = cfg["cases"]["flat"]["shear"]["top_face"] == "rigid_increment"
        sides = (f"{k:g} &mu;t &gamma; L over the six faces" + ("" if rigid else
                 "; this run's top face is free in y and z, so the side faces ease their shear by moving their "
                 "top edge, and this is an upper bound of their share"))
        items.append(
            f"<li><b>Flat-cell shear force</b> (ours {ours:.4g} pN, paper {paper:.4g} pN). A closed form bounds it "
            f"from below: the cytoplasm alone in simple shear carries G &gamma; A = {g:g} Pa &times; {gamma:g} &times; "
            f"{area:.2f} um<sup>2</sup> = {g * gamma * area:.4g} pN, already {g * gamma * area / paper:.1f} times the "
            f"paper's force. The membrane on the side faces, were the top a rigid plate, adds in closed form "
            f"{membrane_share:.4g} pN ({sides}), so continuum and membrane alone give about "
            f"{g * gamma * area + membrane_share:.4g} pN; the prestressed cytoskeleton adds the rest. "
            f"The paper's force corresponds to an "
            f"effective shear modulus of {paper / (gamma * area):.3g} Pa. Study <code>flat_shear_cytoplasm_modulus</code> "
            "(if run) shows our force against G, and <code>flat_shear_top_face</code> each reading of how the top "
            "face is moved (<code>cases.flat.shear.top_face</code>). We cannot make the paper's number agree with "
            "its own moduli.</li>")
    if "dome_vs_flat_nucleus_eps1" in differs:
        items.append("<li><b>Dome against flat nucleus strain.</b> Under the same total force, our dome's nucleus "
                     "strains more than the flat one's, where the paper finds 26% less. Not isolated; candidates: "
                     "the dome's profile is our choice (the paper gives none: <code>geometry.dome</code>), and the "
                     "paper does not say how it spread the force over the dome's top.</li>")
    if "nuc_eps1_flat_comp" in differs:
        eps1 = lookup(summary, "flat", "compression", "hybrid", "nucleus_max_eps1")
        eps3 = lookup(summary, "flat", "compression", "hybrid", "nucleus_min_eps3")
        membrane = cfg["materials"]["membrane"]
        mu_t = membrane["shear_modulus_Pa"] * membrane["thickness_um"]
        slab = cfg["materials"]["cytoplasm"]["shear_modulus_Pa"] * flat["thickness_um"]
        row = validation.set_index("id").loc["nuc_eps1_flat_comp"]
        paper, tol = float(row["paper_value"]), float(row["tolerance"])
        free = -eps3 / 2.0
        against = (f"within the comparison's tolerance of the paper's {paper:g} ({free / paper - 1:+.0%})"
                   if abs(free - paper) <= tol else
                   f"not the paper's {paper:g} either ({free / paper - 1:+.0%}), so the in-plane hold below does not "
                   f"explain the whole difference")
        items.append(
            f"<li><b>Flat compression nucleus strain</b> (ours {eps1:.3g}, paper {paper:g}). Our nucleus is squeezed to "
            f"&epsilon;<sub>3</sub> = {eps3:.3g}; were it free to widen at constant volume, &epsilon;<sub>1</sub> would "
            f"be &minus;&epsilon;<sub>3</sub>/2 = {free:.3g}, {against}. Ours widens much "
            f"less: the slab is held in plane by the membrane on its faces (&mu;t = {mu_t:.4g} pN/um per face against "
            f"the slab's G t = {slab:.3g} pN/um)"
            + (" and by the bottom bonded to the substrate (<code>cases.flat.compression.plates: bonded_bottom</code>)"
               if cfg["cases"]["flat"]["compression"]["plates"] == "bonded_bottom" else "")
            + ", so it is squeezed nearly in volume. Studies <code>flat_compression_faces</code> and "
            "<code>flat_compression_membrane</code> (if run) show the nucleus strain with a sliding bottom and a "
            "softer membrane.</li>")
    ko = sorted(i for i in differs if i.startswith("ko_"))
    if ko:
        items.append(f"<li><b>Knockout ratios</b> ({', '.join(ko)}). Our MTs and IFs carry almost nothing: the AF "
                     "prestress collapses the FA network against the continuum, the IFs stay slack, and a one-node FA "
                     "on the soft continuum is a weak anchor. The section <a href='#readings'>The cytoskeleton "
                     "readings</a> runs every reading the paper leaves open (MT element and route, FA arrangement, "
                     "load axis, the AF set of 60 or 36, prestress order, supports) and says which of them reproduce "
                     "the paper's findings.</li>")
    strains = sorted(i for i in differs if i.startswith(("nuc_eps1", "cyto_shear")))
    if strains:
        items.append(f"<li><b>Peak strains</b> ({', '.join(strains)}): maxima over elements are sensitive to the "
                     "mesh near the cytoskeleton's anchor points, where point forces act on the continuum; the "
                     "summary also has the 99th percentiles (<code>nucleus_eps1_p99</code>). See the mesh "
                     "convergence table."
                     + (" In suspended compression the top pole is pinned "
                        "(<code>cases.suspended.compression.pole_support: pinned</code>), which over-constrains the "
                        "cell: the pins carry load and the nucleus's peak strain sits next to the centre support "
                        "node; <code>free</code> leaves only determinate supports (README, known limitations)."
                        if "nuc_eps1_susp_comp" in strains
                        and cfg["cases"]["suspended"]["compression"]["pole_support"] == "pinned" else "")
                     + "</li>")
    soft = sorted(i for i in differs if i.startswith("stiffening_"))
    if soft:
        lines = []
        for rid in soft:
            r = validation[validation.id == rid].iloc[0]
            slack = lookup(summary, r["model"], r["case"], r["variant"], "AF_slack_count")
            lines.append(f"{r['model']}/{r['case']}/{r['variant']} (ratio {float(r['ours']):.3g}"
                         + (f", {slack:.0f} AFs slack at the end" if np.isfinite(slack) else "") + ")")
        items.append("<li><b>Curves that do not stiffen</b>: " + ", ".join(lines) + ". The prestressed AFs carry "
                     "force from the start; as the cell stretches, AFs across the load direction lose their "
                     "prestress and go slack, which softens the response by about as much as the continuum "
                     "stiffens. The knockouts without AFs stiffen.</li>")
    not_compared = validation[validation.note.astype(str).str.contains("not compared: this config loads")]
    if len(not_compared):
        items.append("<li><b>Not compared</b>: " + ", ".join(not_compared["id"]) + ": this config loads those cases "
                     "less (or more) than the paper did (see the notes in the table).</li>")
    if not items:
        return ""
    return ("<h2 id='differences'>Where we differ from the paper, and why</h2><ul>" + "".join(items) + "</ul>"
            "<p class='note'>Rows that differ and are not named above differ for reasons not isolated yet. Results "
            "on the coarse CI meshes are not expected to match the paper; the default config is the reproduction.</p>")


def _short_reasons(cfg: dict, validation: pd.DataFrame) -> dict:
    """id -> a short 'why' of each row that differs, the gist of `_differences` (first match wins)."""
    differs = set(validation[validation.verdict == DIFFERS]["id"])
    pinned = cfg["cases"]["suspended"]["compression"]["pole_support"] == "pinned"
    groups = [
        ({"shear_force_flat", "shear_stress_flat"},
         "the cytoplasm alone (G gamma A) already carries more than the paper's force: its number does not follow "
         "from its own moduli"),
        ({"dome_vs_flat_nucleus_eps1"}, "the dome's profile and how the force is spread on it are our choices "
                                        "(the paper gives neither); not isolated"),
        ({"nuc_eps1_flat_comp"}, "the slab is held in plane (membrane faces"
         + (", bonded bottom" if cfg["cases"]["flat"]["compression"]["plates"] == "bonded_bottom" else "")
         + "), so the nucleus widens less than at constant volume"),
        ({i for i in differs if i.startswith("ko_")}, "the paper's AF set is not fully given, and our membrane has no "
                                                      "bending stiffness; not isolated"),
        ({"nuc_eps1_susp_comp"} if pinned else set(), "peak over elements, next to the pinned top pole "
                                                      "(cases.suspended.compression.pole_support)"),
        ({i for i in differs if i.startswith(("nuc_eps1", "cyto_shear"))},
         "a peak over elements: sensitive to the mesh near the cytoskeleton's anchor points"),
        ({"tens_modulus_model_from_f_over_a"}, "the paper's stated 3170 Pa is not its own f / a / 0.5 = 3559 Pa: "
                                               "both readings are compared, at most one can agree"),
        ({i for i in differs if i.startswith("stiffening_")}, "AFs across the load direction go slack and soften "
                                                              "the curve"),
    ]
    why = {}
    for ids, text in groups:
        for rid in sorted(ids & differs):
            why.setdefault(rid, text)
    return why


def _why(row, reasons: dict, expected: bool) -> str:
    """Short reason of one validation row's verdict, from `_short_reasons` or the row's note."""
    note = str(row["note"])
    if "not compared:" in note:
        return "not compared:" + note.split("not compared:", 1)[1]
    if row["verdict"] == NOT_COMPUTED:
        if "ours: " in note:
            return note.split("ours: ", 1)[1]
        return "the run is not in this config, or it failed"
    if row["verdict"] == AGREES:
        rule = str(row["tolerance_rule"]).split(":")[0].split(" (")[0].strip()
        return f"within {rule}" if rule else ""
    if row["id"] in reasons:
        return reasons[row["id"]]
    return "not isolated yet" if expected else "coarse check mesh: agreement not expected"


def _headline(cfg: dict, validation: pd.DataFrame, status: pd.DataFrame, config_name: str | None) -> list[str]:
    """The top of the report: the paper, the config and its mesh, the pipeline's verdict, the
    paper's numbers counted apart from our checks, and the paper's numbers in a compact table."""
    parts = []
    labels = {"authors": "authors", "journal": "journal", "year": "year", "doi": "DOI"}
    missing = [labels[k] for k in labels if not PAPER[k]]
    given = [_e(PAPER[k]) for k in ("authors", "journal", "year") if PAPER[k]]
    given += [f"doi:{_e(PAPER['doi'])}"] if PAPER["doi"] else []
    parts.append(f"<p class='cite'>Reproduces: <i>{_e(PAPER['title'])}</i> ({_e(PAPER['type'])})"
                 + "".join(f", {g}" for g in given) + "."
                 + (f" <span class='note'>The paper's text names no "
                    f"{' or '.join([', '.join(missing[:-1]), missing[-1]] if len(missing) > 1 else missing)}.</span>"
                    if missing else "") + "</p>")
    mesh_text, expected = mesh_density(cfg)
    parts.append(f"<div class='{'meta' if expected else 'warn'}'><b>Config:</b> "
                 f"<code>{_e(config_name or 'not recorded')}</code><br><b>Mesh:</b> "
                 f"{_e(mesh_text.removeprefix('Mesh: '))}</div>")
    required = list(cfg["validation"]["required"])
    split = verdict_split(validation, status, required)
    runs, paper_line, checks_line, required_line = split_sentences(split)
    failed = status[status.status != "converged"]
    by_id = dict(zip(validation["id"], validation["verdict"]))
    req_bad = [rid for rid in required if by_id.get(rid) != AGREES]
    if len(failed) or req_bad:
        lines = [f"<li>run <b>{_e(r.model)}/{_e(r.case)}/{_e(r.variant)}</b> FAILED at step {_e(r.step)}, load fraction "
                 f"{_e(r.load_fraction)}: {_e(r.message)}</li>" for r in failed.itertuples()]
        lines += [f"<li>required check <b>{_e(rid)}</b>: {_e(by_id.get(rid, 'no such row'))}</li>" for rid in req_bad]
        parts.append(f"<div class='fail'><b>This pipeline run did not pass.</b> {_e(runs)} {_e(required_line)}"
                     f"<ul>{''.join(lines)}</ul></div>")
    else:
        parts.append(f"<div class='ok'><b>The pipeline ran cleanly:</b> {_e(runs)} {_e(required_line)} "
                     "That is not the same as reproducing the paper: see its numbers below.</div>")
    parts.append(f"<p class='counts'><b>{_e(paper_line)}</b> {_e(checks_line)}</p>")
    paper = validation[validation["kind"].isin(PAPER_KINDS)]
    reasons = _short_reasons(cfg, validation)
    rows = []
    for _, r in paper.iterrows():
        unit = "" if str(r["unit"]) in ("1", "") else f" {r['unit']}"
        if str(r["paper_value"]):
            value = str(r["paper_value"]) + (f" +/- {r['paper_plus_minus']}" if str(r["paper_plus_minus"]) else "") + unit
        else:
            value = f"\"{str(r['note']).split(';')[0].strip(chr(34))}\" (no number)"
        where = "" if r["model"] == "all" else f" ({r['model']}/{r['case']}/{r['variant']})"
        ours = pd.to_numeric(pd.Series([r["ours"]]), errors="coerce").iloc[0]
        rows.append({"quantity": f"{r['id']}: {r['quantity']}{where}", "paper": value,
                     "ours": (_fmt(float(ours)) + unit) if np.isfinite(ours) else "",
                     "verdict": r["verdict"], "why": _why(r, reasons, expected)})
    compact = pd.DataFrame(rows, columns=["quantity", "paper", "ours", "verdict", "why"])
    parts.append("<h2 id='paper-numbers'>The paper's numbers</h2>"
                 + ("" if expected else "<p>On this mesh the paper's numbers are not expected to agree; a difference "
                                        "here is not a finding about the models.</p>")
                 + "<div class='scroll'>" + _table(compact, row_class=lambda r: str(r["verdict"]).replace(" ", ""))
                 + "</div><p class='note'>Longer explanations: <a href='#differences'>where we differ, and why</a>. "
                 f"The internal checks ({split['checks']['total']} rows: curve stiffening, the paper's statements "
                 "without a number, consistency) and every column: <a href='#validation'>the full table</a>.</p>")
    return parts


def build_report(cfg: dict, results_dir, out_dir, config_name: str | None = None) -> Path:
    """Write out_dir/index.html and out_dir/figures/*.png from a results folder; returns index.html."""
    from endopipe.results import render
    from endopipe.results.experimental import ExperimentalCurveError, validate_experimental_dir
    from endopipe.results.readings_report import readings_section

    results, out = Path(results_dir), Path(out_dir)
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    summary = pd.read_csv(results / "summary.csv")
    status = pd.read_csv(results / "run_status.csv", keep_default_na=False)
    validation = pd.read_csv(results / "validation.csv", keep_default_na=False)
    warnings: list[str] = []
    parts = ["<h1>endopipe report</h1>", *_headline(cfg, validation, status, config_name),
             f"<p class='note'>endopipe {__version__}: finite-element bendotensegrity models of endothelial cells, "
             "every load case and knockout of the reproduced paper. Units: um, pN, Pa; strains are logarithmic "
             "principal strains unless named otherwise.</p>"]
    counts = validation["verdict"].value_counts().to_dict()
    glance = ", ".join(f"{counts.get(k, 0)} {k}" for k in (AGREES, DIFFERS, NOT_COMPUTED))

    # models
    parts.append("<h2 id='models'>The models and their cytoskeletons</h2><div class='grid'>")
    for model in cfg["models"]:
        png = results / "topology" / f"{model}.png"
        if png.exists():
            shutil.copyfile(png, figs / f"topology_{model}.png")
            parts.append(_img(f"figures/topology_{model}.png", f"{model}: cytoskeleton (topology section of the config)"))
        pre = results / "runs" / model / CASE_OF_OVERVIEW.get(model, "compression") / "hybrid" / "prestressed.vtu"
        if pre.exists():
            err = _render(render.render_model_overview, pre, figs / f"overview_{model}.png")
            if err:
                warnings.append(f"overview of {model}: {err}")
            else:
                parts.append(_img(f"figures/overview_{model}.png", f"{model}: cell, nucleus and cytoskeleton (undeformed)"))
    parts.append("</div>")
    for name, title in (("topology/counts.csv", "Cytoskeleton counts, ours beside the paper's"),
                        ("meshes/quality.csv", "Meshes and element quality")):
        if (results / name).exists():
            parts.append(f"<h3>{_e(title)}</h3>{_table(pd.read_csv(results / name))}")

    # prestressed state
    pre = summary[summary.quantity.str.startswith("prestress_") & (summary.variant == "hybrid")]
    if len(pre):
        wide = pre.pivot_table(index=["model", "case"], columns="quantity", values="value").reset_index()
        parts.append("<h2 id='prestress'>The prestressed state</h2><p>What the AF/AB prestrain alone does to each "
                     "cell, before any load (the paper does not report it): FA displacements, change of cell height "
                     "and volume, and the AF/AB strain left after equilibrium (engineering strain against the meshed "
                     "length; the prestrain is a stress-free strain of -0.24).</p>" + _table(wide))

    # curves
    try:
        experimental = validate_experimental_dir(Path("data") / "experimental")
    except ExperimentalCurveError as exc:
        experimental = []
        warnings.append(f"experimental curves not used: {exc}")
    parts.append("<h2 id='curves'>Force-deformation curves</h2><div class='grid'>")
    cases = summary[["model", "case"]].drop_duplicates().itertuples(index=False)
    curve_notes = []
    for model, case in cases:
        variants = [v for v in VARIANTS if ((status.model == model) & (status.case == case) & (status.variant == v)).any()]
        png = figs / f"curve_{model}_{case}.png"
        notes = curves_figure(results, model, case, variants, experimental, png, _diameter_um(cfg, model))
        curve_notes += [f"{model}/{case}: {n}" for n in notes]
        parts.append(_img(png.relative_to(out).as_posix(), f"{model} {case}"))
    parts.append("</div>")
    if experimental:
        parts.append("<p>Experimental curves used: " + ", ".join(_e(f"{c.name} ({c.provenance.get('source')}, "
                                                                   f"{c.provenance.get('figure')})") for c in experimental) + ".</p>")
    parts.append("<p><b>Missing experimental curves.</b> The experimental force-deformation curves of the paper's "
                 "Figures 6-8 (Caille et al. 2002; Ghaffari et al. 2017; Deguchi et al. 2007) and the experimental "
                 "cell diameters D_exp of its normalisation F_N = F (D/D_exp)^2 are not available to us"
                 + ("" if experimental else ", and data/experimental/ holds none, so no curve is overlaid")
                 + ". Add digitised curves as described in data/experimental/README.md; they are then normalised, "
                 "overlaid and scored here.</p>")
    if curve_notes:
        parts.append("<ul class='note'>" + "".join(f"<li>{_e(n)}</li>" for n in curve_notes) + "</ul>")

    # knockouts
    knockout_figure(summary, figs / "knockouts.png")
    ratios = summary[summary.quantity == "force_ratio_to_hybrid"][["model", "case", "variant", "value"]]
    parts.append("<h2 id='knockouts'>Knockouts (paper Figures 15-16)</h2>" + _img("figures/knockouts.png", "knockouts")
                 + _table(ratios.rename(columns={"value": "force_ratio_to_hybrid"})))

    # the cytoskeleton readings
    section, section_warnings = readings_section(cfg, results, out)
    parts.append(section)
    warnings += section_warnings

    # strain pictures
    parts.append("<h2 id='strains'>Nucleus and cytoplasm strains (final state, hybrid)</h2><div class='grid'>")
    for r in status[(status.status == "converged") & (status.variant == "hybrid")].itertuples():
        final = results / "runs" / r.model / r.case / r.variant / "final.vtu"
        for field, label in (("eps1_log_max", "eps1"), ("eps3_log_min", "eps3")):
            png = figs / f"nucleus_{r.model}_{r.case}_{label}.png"
            err = _render(render.render_nucleus_strain, final, field, png,
                          title=f"{r.model} {r.case} hybrid: nucleus {label}")
            if err:
                warnings.append(f"nucleus {label} of {r.model}/{r.case}: {err}")
            else:
                parts.append(_img(png.relative_to(out).as_posix(), f"{r.model} {r.case}: nucleus {label}"))
        if r.case == "shear":
            png = figs / f"cytoplasm_shear_{r.model}.png"
            err = _render(render.render_cytoplasm_shear, final, png)
            if err:
                warnings.append(f"cytoplasm shear of {r.model}: {err}")
            else:
                parts.append(_img(png.relative_to(out).as_posix(), f"{r.model} shear: cytoplasm shear strain"))
    parts.append("</div>")

    # validation
    # (the verdict next to the id, the wide text columns last, so the verdict shows on a narrow screen)
    cols = ["id", "verdict", "ours", "paper_value", "paper_plus_minus", "unit", "relative_difference", "kind",
            "model", "case", "variant", "quantity", "required", "tolerance_rule", "note"]
    shown = validation.reindex(columns=cols)
    shown["ours"] = pd.to_numeric(shown["ours"], errors="coerce")
    shown["relative_difference"] = pd.to_numeric(shown["relative_difference"], errors="coerce")
    _, paper_line, checks_line, _ = split_sentences(verdict_split(validation, status, cfg["validation"]["required"]))
    parts.append("<h2 id='validation'>The paper against ours (results/validation.csv)</h2>"
                 f"<p>{_e(paper_line)} {_e(checks_line)} All {len(validation)} rows: {glance}. Tolerances and their "
                 "reasons are in the config (<code>validation.tolerances</code>).</p><div class='scroll'>"
                 + _table(shown, row_class=lambda r: str(r["verdict"]).replace(" ", "")) + "</div>")
    parts.append(_differences(cfg, validation, summary))

    # mesh convergence and studies
    conv = cfg["validation"]["mesh_convergence_study"]
    studies_dir = results / "studies"
    if conv and (studies_dir / conv / "changes.csv").exists():
        ch = pd.read_csv(studies_dir / conv / "changes.csv")
        ch = ch[ch.quantity.isin(["nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "reaction_force_at_max",
                                  "cytoplasm_max_shear_strain", "shear_force_pN", "secant_modulus"])]
        parts.append(f"<h2 id='convergence'>Mesh convergence (study {_e(conv)})</h2><p>Change of each quantity when the "
                     "element size is halved (paper: nucleus strains changed by 3-4%).</p>" + _table(ch))
    else:
        parts.append("<h2 id='convergence'>Mesh convergence</h2><p>Not run in this config "
                     "(<code>validation.mesh_convergence_study</code>).</p>")
    parts.append("<h2 id='studies'>Studies</h2>")
    if not cfg.get("studies"):
        parts.append("<p>No study in this config.</p>")
    for name, spec in (cfg.get("studies") or {}).items():
        if not spec.get("enabled", True):
            continue
        plot = studies_dir / name / "plot.png"
        if plot.exists():
            shutil.copyfile(plot, figs / f"study_{name}.png")
            parts.append(f"<h3>{_e(name)}</h3><p>{_e(spec.get('description', ''))}</p>"
                         + _img(f"figures/study_{name}.png", name))
        else:
            parts.append(f"<h3>{_e(name)}</h3><p>not run yet</p>")

    if warnings:
        parts.append("<h2>Warnings</h2><ul>" + "".join(f"<li>{_e(w)}</li>" for w in warnings) + "</ul>")
    parts.append(_provenance(cfg, status))
    page = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>endopipe report</title>"
            f"<style>{CSS}</style></head><body>{''.join(parts)}</body></html>\n")
    index = out / "index.html"
    write_text(index, page)
    return index


CASE_OF_OVERVIEW = {"suspended": "compression", "adherent": "compression", "flat": "shear", "dome": "shear"}


def _diameter_um(cfg: dict, model: str) -> float:
    g = cfg["geometry"]
    if model == "suspended":
        return g["suspended"]["cell_diameter_um"]
    if model == "adherent":
        return g["adherent"]["base_diameter_um"]
    return 2.0 * g["flat"]["edge_um"]
