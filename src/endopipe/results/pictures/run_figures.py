"""The standard pictures of one run (nucleus strains, and the cytoplasm section for shear), and
the command ``python -m endopipe.results.pictures.run_figures RUN_DIR OUT_DIR CASE``."""
from __future__ import annotations

import re
import sys
from pathlib import Path

from endopipe.results.pictures.nucleus import render_nucleus_strain
from endopipe.results.pictures.section import render_cytoplasm_shear


def render_run_figures(run_dir, out_dir, case, *, model=None, variant=None) -> list[Path]:
    """The standard pictures of one run (run_dir = results/runs/{model}/{case}/{variant}).

    From final.vtu: the nucleus surface coloured by eps1_log_max and by eps3_log_min, and for
    case "shear" the cytoplasm's shear strain on the central section.  Files
    ``{model}_{case}_{variant}_nucleus_eps1.png``, ``..._nucleus_eps3.png``,
    ``..._cytoplasm_shear.png`` in out_dir; returns their paths.
    """
    run_dir, out_dir = Path(run_dir), Path(out_dir)
    model = model or run_dir.parent.parent.name
    variant = variant or run_dir.name
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", f"{model}{case}{variant}"):
        raise ValueError(f"model / case / variant must be plain names, got {model!r} / {case!r} / {variant!r}")
    final = run_dir / "final.vtu"
    stem = f"{model}_{case}_{variant}"
    out = []
    for fld, short in (("eps1_log_max", "eps1"), ("eps3_log_min", "eps3")):
        png = out_dir / f"{stem}_nucleus_{short}.png"
        render_nucleus_strain(final, fld, png, run=(model, case, variant))
        out.append(png)
    if case == "shear":
        png = out_dir / f"{stem}_cytoplasm_shear.png"
        render_cytoplasm_shear(final, png, run=(model, case, variant))
        out.append(png)
    return out


def main(argv=None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m endopipe.results.pictures.run_figures",
                                description=render_run_figures.__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("out_dir")
    p.add_argument("case")
    a = p.parse_args(argv)
    for path in render_run_figures(a.run_dir, a.out_dir, a.case):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
