"""Atomic file writes: write to `<name>.tmp` beside the target, then rename over it, so an
interrupted job never leaves a file that looks complete."""
from __future__ import annotations

import os
from pathlib import Path


def write_text(path, text: str) -> None:
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def write_csv(path, df) -> None:
    """A pandas DataFrame as CSV, without the index."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    df.to_csv(tmp, index=False)
    os.replace(tmp, path)


def write_with(path, write) -> None:
    """Whatever `write(tmp)` writes to the path `tmp` it is given (a library writer that takes a
    file name, or several passes over one file); removed again if `write` raises."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_figure(fig, path, **savefig_kw) -> None:
    """A matplotlib figure, through `<name>.tmp<suffix>` (matplotlib takes the image format from
    the suffix); `savefig_kw` go to `fig.savefig`."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp" + path.suffix)
    fig.savefig(tmp, **savefig_kw)
    os.replace(tmp, path)
