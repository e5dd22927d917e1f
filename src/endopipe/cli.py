"""Command-line interface: `endopipe <command> ...` (also `python -m endopipe.cli`).

Every command that takes a config reads it with `endopipe.config.load_config` and accepts
repeated `--set key.path=value` overrides (values read as YAML).  A bad config or argument
prints one message to stderr and exits with status 2.  Heavy modules (gmsh, the mesher, the
cytoskeleton generator) are imported only by the command that needs them.
"""
from __future__ import annotations

import argparse
import sys

from endopipe import __version__
from endopipe.config import ConfigError, dump_config, load_config, parse_override
from endopipe.frame_summary import SummaryInputError

MODELS = ("suspended", "adherent", "flat", "dome")  # as endopipe.geometry.MODELS, without importing numpy


class UsageError(Exception):
    """A bad argument (exit status 2)."""


def _add_config_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, metavar="FILE", help="YAML config file (e.g. config/config.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override one config value, e.g. --set mesh.size_factor=2 (repeatable; value read as YAML)")


def _add_model_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", required=True, choices=MODELS, help="cell model")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="endopipe",
        description="Finite-element bendotensegrity models of endothelial cells (units: um, pN, Pa).")
    parser.add_argument("--version", action="version", version=f"endopipe {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("check-config", help="validate a config and print it resolved (defaults filled) as YAML",
                       description="Validate a config file and print the resolved config (every default filled) as YAML.")
    _add_config_args(p)
    p.set_defaults(func=cmd_check_config)

    p = sub.add_parser("topology", help="build the cytoskeleton of one model (JSON + picture)",
                       description="Build the cytoskeleton topology (FAs, centrosome, MTs, AFs/ABs, IFs) of one model.")
    _add_config_args(p)
    _add_model_arg(p)
    p.add_argument("--out-json", required=True, metavar="FILE", help="topology JSON to write")
    p.add_argument("--out-png", required=True, metavar="FILE", help="picture of the cytoskeleton to write")
    p.set_defaults(func=cmd_topology)

    p = sub.add_parser("mesh", help="mesh one model around its cytoskeleton (VTU, NPZ, quality JSON)",
                       description="Mesh the cell and nucleus of one model with the cytoskeleton's end points as nodes.")
    _add_config_args(p)
    _add_model_arg(p)
    p.add_argument("--topology", required=True, metavar="TOPO_JSON", help="topology JSON written by `endopipe topology`")
    p.add_argument("--out-vtu", required=True, metavar="FILE", help="mesh for ParaView (VTU)")
    p.add_argument("--out-npz", required=True, metavar="FILE", help="mesh arrays for the solver (NPZ)")
    p.add_argument("--out-quality", required=True, metavar="FILE", help="element-quality summary (JSON)")
    p.set_defaults(func=cmd_mesh)

    p = sub.add_parser("collect-frame", help="tabulate mesh quality and cytoskeleton counts of all models (CSV)",
                       description="Collect the per-model quality and topology JSON files into two CSV tables, one row per model.")
    p.add_argument("--quality", nargs="+", required=True, metavar="Q_JSON", help="mesh quality JSON files")
    p.add_argument("--topology", nargs="+", required=True, metavar="T_JSON", help="topology JSON files")
    p.add_argument("--out-quality-csv", required=True, metavar="FILE", help="quality table to write")
    p.add_argument("--out-counts-csv", required=True, metavar="FILE", help="cytoskeleton counts table to write")
    p.set_defaults(func=cmd_collect_frame)

    p = sub.add_parser("solve", help="run one load case of one model in one knockout variant",
                       description="Run one (model, case, variant) job: prestress, then the load case; writes "
                                   "curve.csv, summary.json, filaments.csv, final.vtu, prestressed.vtu and solver.log.")
    _add_config_args(p)
    _add_model_arg(p)
    p.add_argument("--case", required=True, choices=("compression", "tension", "shear"), help="load case")
    p.add_argument("--variant", required=True, choices=("hybrid", "no_AF", "no_MT", "no_IF", "no_CSK"),
                   help="cytoskeleton knockout variant")
    p.add_argument("--mesh", required=True, metavar="NPZ", help="mesh arrays written by `endopipe mesh`")
    p.add_argument("--topology", required=True, metavar="TOPO_JSON", help="topology JSON written by `endopipe topology`")
    p.add_argument("--out-dir", required=True, metavar="DIR", help="run folder to write")
    p.add_argument("--shear-reference", metavar="SUMMARY_JSON",
                   help="dome shear only: the flat model's shear summary.json whose shear force is applied")
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("collect-runs", help="tidy table of every run's quantities (results/summary.csv)",
                       description="Collect run summary.json files into one CSV: model, case, variant, quantity, value, unit.")
    p.add_argument("--summaries", nargs="+", required=True, metavar="SUMMARY_JSON")
    p.add_argument("--out-csv", required=True, metavar="FILE")
    p.set_defaults(func=cmd_collect_runs)
    return parser


def _config(args) -> dict:
    overrides = dict(parse_override(text) for text in args.overrides)
    return load_config(args.config, overrides)


def _lazy(module: str, name: str):
    import importlib

    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name == module:
            raise UsageError(f"{module} is not available in this installation of endopipe {__version__}") from None
        raise
    return getattr(mod, name)


def cmd_check_config(args) -> int:
    sys.stdout.write(dump_config(_config(args)))
    return 0


def cmd_topology(args) -> int:
    cfg = _config(args)
    write_topology = _lazy("endopipe.topology", "write_topology")
    write_topology(args.model, cfg, args.out_json, args.out_png)
    return 0


def cmd_mesh(args) -> int:
    cfg = _config(args)
    write_mesh = _lazy("endopipe.mesh", "write_mesh")
    write_mesh(args.model, cfg, args.topology, args.out_vtu, args.out_npz, args.out_quality)
    return 0


def cmd_collect_frame(args) -> int:
    from endopipe.frame_summary import collect_frame

    collect_frame(args.quality, args.topology, args.out_quality_csv, args.out_counts_csv)
    return 0


def cmd_solve(args) -> int:
    cfg = _config(args)
    from endopipe.loadcases import CASES

    if args.case not in CASES[args.model]:
        raise UsageError(f"model {args.model!r} has no case {args.case!r}; its cases: {', '.join(CASES[args.model])}")
    if (args.model == "dome") != (args.shear_reference is not None):
        raise UsageError("--shear-reference is required for dome/shear and allowed only there")
    from endopipe.newton import SolverError
    from endopipe.run import run_job

    try:
        run_job(args.model, args.case, args.variant, cfg, args.mesh, args.topology, args.out_dir, args.shear_reference)
    except SolverError as exc:
        print(f"endopipe solve: {exc}", file=sys.stderr)
        return 1
    return 0


def cmd_collect_runs(args) -> int:
    from endopipe.run import collect_summaries

    collect_summaries(args.summaries, args.out_csv)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `endopipe` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"endopipe {args.command}: {exc}", file=sys.stderr)
    except (UsageError, SummaryInputError) as exc:
        print(f"endopipe {args.command}: error: {exc}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
