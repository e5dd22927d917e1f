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
