"""The small HTML pieces the report's sections are built from: escaped text, tables, figures,
a picture drawn without stopping the report, and the page with its style sheet."""
from __future__ import annotations

import html

import numpy as np
import pandas as pd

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


def escape_html(text) -> str:
    """`text` (any value, as str) with &, <, > and quotes escaped."""
    return html.escape(str(text))


def format_cell(x) -> str:
    """A table cell's text: strings as they are, integers (and integral floats) without decimals,
    other numbers to 4 significant digits, None and non-finite floats empty."""
    if isinstance(x, str):
        return x
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return ""
    if isinstance(x, (int, np.integer)) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e6):
        return f"{x:.0f}" if isinstance(x, float) else str(x)
    return f"{x:.4g}"


def table_html(df: pd.DataFrame, row_class=None) -> str:
    """`df` as a table, each cell of class its column's name; row_class(row): the class of a row."""
    head = "".join(f"<th>{escape_html(c)}</th>" for c in df.columns)
    body = []
    for _, r in df.iterrows():
        cls = f' class="{row_class(r)}"' if row_class else ""
        cells = "".join(f'<td class="{escape_html(c)}">{escape_html(format_cell(r[c]))}</td>' for c in df.columns)
        body.append(f"<tr{cls}>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def figure_html(rel: str, caption: str) -> str:
    """A figure of the image at `rel` (relative to the page) with its caption."""
    return (f'<figure><img src="{escape_html(rel)}" alt="{escape_html(caption)}">'
            f'<figcaption>{escape_html(caption)}</figcaption></figure>')


def try_render(fn, *args, **kwargs) -> str | None:
    """Call the picture function fn(*args, **kwargs): None when it worked, else its error as text."""
    try:
        fn(*args, **kwargs)
        return None
    except Exception as exc:  # a picture that cannot be drawn must not hide the rest of the report
        return f"{type(exc).__name__}: {exc}"


def html_page(title: str, body: str) -> str:
    """The whole page: `body` under a head with `title` and the style sheet."""
    return (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{title}</title>"
            f"<style>{CSS}</style></head><body>{body}</body></html>\n")
