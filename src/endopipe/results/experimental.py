"""Experimental force-deformation curves: file format, loader, normalisation and score.

The paper compares its simulated curves with experimental ones (its Figures 6-8: Caille et
al. 2002, compression of suspended and adherent cells; Ghaffari et al. 2017; Deguchi et al.
2007, tension by micropipettes).  Those curves are not available to us, so none ships: a user
who digitises one drops a CSV file into ``data/experimental/`` and it is loaded, normalised,
overlaid and scored.  Units everywhere: um, pN, Pa.

File format (``data/experimental/<name>.csv``; ``data/experimental/README.md`` shows an example)
-------------------------------------------------------------------------------------------------
1. Provenance header: the first lines of the file, each ``# key: value`` (split at the first
   colon, so values may contain colons).  A bare ``#`` line is ignored.  Keys:

   ======================  ========  ===========================================================
   key                     required  value
   ======================  ========  ===========================================================
   source                  yes       citation of the publication (or data set) the curve is from
   figure                  yes       figure / panel in the source, e.g. "Fig. 3b"
   digitised_by            yes       how it was digitised: tool, person, date -- or "author data"
   model                   yes       model cell it is compared with: suspended, adherent, flat, dome
   case                    yes       load case: compression, tension, shear
   D_exp_um                yes       diameter of the experimental cell, um, a number > 0
   deformation_definition  yes       how the source defines the deformation (free text)
   notes                   no        anything else (free text)
   ======================  ========  ===========================================================

   Any other key is an error (typo protection); a key may appear once.

2. A CSV table (comma separated, one row of column names) with the columns

   * ``deformation_1`` -- dimensionless fraction (not percent), the pipeline's definition:
     plate travel / diameter (compression, must be < 1), elongation / L0 (tension), top
     displacement / height (shear); >= 0 and strictly increasing; at least 2 rows;
   * exactly one force column: ``force_pN``, ``force_nN`` or ``force_uN`` (converted to pN),
     positive in the loading direction like the model's reaction force (compressive force
     positive for compression, tensile force positive for tension);
   * optionally the standard deviation in the same choice of units: ``force_sd_pN``,
     ``force_sd_nN`` or ``force_sd_uN`` (>= 0).

   Every cell must be a finite number.  Any other column is an error.

Normalisation (paper): the experimental force is scaled to the model cell's size,
``F_N = F_exp (D / D_exp)^2`` with D the model cell's diameter: at equal stress the force
scales with the loaded area ~ D^2.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from endopipe import names
from endopipe.job.cases import case_names, main_load_steps

MODELS = names.MODELS

REQUIRED_HEADER_KEYS = ("source", "figure", "digitised_by", "model", "case", "D_exp_um",
                        "deformation_definition")
OPTIONAL_HEADER_KEYS = ("notes",)
ALLOWED_HEADER_KEYS = REQUIRED_HEADER_KEYS + OPTIONAL_HEADER_KEYS

DEFORMATION_COLUMN = "deformation_1"
FORCE_UNIT_TO_PN = {"pN": 1.0, "nN": 1.0e3, "uN": 1.0e6}
FORCE_COLUMNS = tuple(f"force_{unit}" for unit in FORCE_UNIT_TO_PN)
FORCE_SD_COLUMNS = tuple(f"force_sd_{unit}" for unit in FORCE_UNIT_TO_PN)
ALLOWED_COLUMNS = (DEFORMATION_COLUMN,) + FORCE_COLUMNS + FORCE_SD_COLUMNS

DEFAULT_RELATIVE_ERROR_FLOOR_FRACTION = 0.05
"""Floor of the relative-error denominator, as a fraction of the largest |F_N| compared."""

_FORMAT_HINT = "see data/experimental/README.md for the format"


class ExperimentalCurveError(ValueError):
    """An experimental curve file (or directory of them) breaks the format."""


@dataclass
class ExperimentalCurve:
    """One experimental force-deformation curve, forces in pN (not yet normalised)."""

    name: str                      # file name without .csv
    provenance: dict               # header key -> value (strings, as written)
    deformation: np.ndarray        # dimensionless, strictly increasing, >= 0
    force_pN: np.ndarray
    force_sd_pN: np.ndarray | None
    D_exp_um: float
    model: str
    case: str
    path: Path | None = field(default=None, compare=False)


def _fail(path, message: str):
    raise ExperimentalCurveError(f"{path}: {message}")


def _read_header(path: Path, lines: list[str]) -> tuple[dict, int]:
    """Parse the leading ``# key: value`` lines; returns (header, index of first table line)."""
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].lstrip().startswith("#"):
        text = lines[i].lstrip()[1:].strip()
        i += 1
        if not text:
            continue
        if ":" not in text:
            _fail(path, f"line {i}: header line {lines[i - 1].strip()!r} is not '# key: value'; "
                        f"write free text as '# notes: ...'")
        key, value = (part.strip() for part in text.split(":", 1))
        if key not in ALLOWED_HEADER_KEYS:
            _fail(path, f"line {i}: unknown header key {key!r}; allowed keys are "
                        f"{', '.join(ALLOWED_HEADER_KEYS)} (check the spelling)")
        if key in header:
            _fail(path, f"line {i}: header key {key!r} appears twice; give it once")
        if not value:
            _fail(path, f"line {i}: header key {key!r} has an empty value; fill it in")
        header[key] = value
    missing = [k for k in REQUIRED_HEADER_KEYS if k not in header]
    if missing:
        _fail(path, f"missing header key(s) {', '.join(missing)}; add a line '# {missing[0]}: ...' "
                    f"for each before the table ({_FORMAT_HINT})")
    return header, i


def _check_header_values(path: Path, header: dict) -> float:
    if header["model"] not in MODELS:
        _fail(path, f"header key 'model' is {header['model']!r}; allowed values are {', '.join(MODELS)}")
    if header["case"] not in case_names():
        _fail(path, f"header key 'case' is {header['case']!r}; allowed values are {', '.join(case_names())}")
    raw = header["D_exp_um"]
    try:
        d_exp_um = float(raw)
    except ValueError:
        d_exp_um = math.nan
    if not (math.isfinite(d_exp_um) and d_exp_um > 0):
        _fail(path, f"header key 'D_exp_um' is {raw!r}; it must be a positive number, the experimental "
                    f"cell diameter in um, without unit text (e.g. '# D_exp_um: 15.5')")
    return d_exp_um


def _column_problem(column: str) -> str:
    """Explain why `column` is not an allowed column name."""
    allowed = f"allowed columns are {', '.join(ALLOWED_COLUMNS)}"
    low = column.lower()
    if low.startswith("deformation") or low in ("strain", "strain_1", "deformation"):
        return (f"column {column!r} is not allowed: deformation must be the dimensionless fraction in a "
                f"column named {DEFORMATION_COLUMN!r} (a percentage divided by 100; a length divided by "
                f"the diameter, L0 or height); {allowed}")
    if low.startswith("force"):
        units = ", ".join(FORCE_UNIT_TO_PN)
        return (f"column {column!r} has no recognised force unit: name it force_<unit> (or force_sd_<unit>) "
                f"with unit one of {units} (case-sensitive), e.g. force_pN, force_nN, force_uN; "
                f"convert other units first; {allowed}")
    return f"unknown column {column!r}; {allowed}"


def _numeric_column(path: Path, table: pd.DataFrame, column: str, line_of_row: list[int]) -> np.ndarray:
    raw = table[column]
    values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
    for row, (text, value) in enumerate(zip(raw, values)):
        line = line_of_row[row]
        if text is None or (isinstance(text, float) and math.isnan(text)) or str(text).strip() == "":
            _fail(path, f"column {column!r}, line {line}: empty cell; every row needs a number "
                        f"(delete the row if the point is missing)")
        if not math.isfinite(value):
            kind = "not a number" if math.isnan(value) and str(text).strip().lower() not in ("nan", "-nan") \
                else "NaN or infinite, which is not allowed"
            _fail(path, f"column {column!r}, line {line}: value {str(text).strip()!r} is {kind}; "
                        f"write a plain finite number such as 0.12 (no units, '.' as decimal point)")
    return values


def load_experimental_curve(path) -> ExperimentalCurve:
    """Read and check one experimental curve file; forces are converted to pN (not normalised).

    Raises ExperimentalCurveError naming the file, the header key or column, the bad value
    and the fix.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        _fail(path, f"cannot be read as a UTF-8 text file ({err})")
    lines = text.splitlines()
    header, table_start = _read_header(path, lines)
    d_exp_um = _check_header_values(path, header)

    table_lines = [(number, line) for number, line in enumerate(lines[table_start:], start=table_start + 1)
                   if line.strip()]
    line_of_row = [number for number, _ in table_lines[1:]]  # 1-based file line of each data row
    table_text = "\n".join(line for _, line in table_lines)
    if not table_text.strip():
        _fail(path, f"no table after the header; add a line '{DEFORMATION_COLUMN},force_pN' and the data rows")
    try:
        table = pd.read_csv(io.StringIO(table_text), dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        _fail(path, f"the table is not valid CSV ({err}); use ',' between the values, one row per point")
    table.columns = [str(c).strip() for c in table.columns]

    columns = list(table.columns)
    duplicated = sorted({c.rsplit(".", 1)[0] for c in columns if "." in c and c.rsplit(".", 1)[0] in columns})
    if duplicated:
        _fail(path, f"column(s) {', '.join(duplicated)} appear more than once; give each column once")
    for column in columns:
        if column not in ALLOWED_COLUMNS:
            _fail(path, _column_problem(column))
    if DEFORMATION_COLUMN not in columns:
        _fail(path, f"missing column {DEFORMATION_COLUMN!r} (dimensionless deformation); "
                    f"the table needs {DEFORMATION_COLUMN} and one of {', '.join(FORCE_COLUMNS)}")
    force_columns = [c for c in FORCE_COLUMNS if c in columns]
    if len(force_columns) != 1:
        what = "missing force column" if not force_columns else f"several force columns ({', '.join(force_columns)})"
        _fail(path, f"{what}; give exactly one of {', '.join(FORCE_COLUMNS)}")
    sd_columns = [c for c in FORCE_SD_COLUMNS if c in columns]
    if len(sd_columns) > 1:
        _fail(path, f"several force standard deviation columns ({', '.join(sd_columns)}); give at most one of "
                    f"{', '.join(FORCE_SD_COLUMNS)}")
    if len(table) < 2:
        _fail(path, f"the table has {len(table)} data row(s); a curve needs at least 2 points")

    deformation = _numeric_column(path, table, DEFORMATION_COLUMN, line_of_row)
    force_column = force_columns[0]
    force_pN = _numeric_column(path, table, force_column, line_of_row) * FORCE_UNIT_TO_PN[force_column[6:]]
    force_sd_pN = None
    if sd_columns:
        sd_column = sd_columns[0]
        force_sd_pN = _numeric_column(path, table, sd_column, line_of_row) * FORCE_UNIT_TO_PN[sd_column[9:]]
        if (force_sd_pN < 0).any():
            row = int(np.argmax(force_sd_pN < 0))
            _fail(path, f"column {sd_column!r}, line {line_of_row[row]}: negative standard deviation "
                        f"{table[sd_column].iloc[row]!r}; it must be >= 0")

    if (deformation < 0).any():
        row = int(np.argmax(deformation < 0))
        _fail(path, f"column {DEFORMATION_COLUMN!r}, line {line_of_row[row]}: negative deformation "
                    f"{table[DEFORMATION_COLUMN].iloc[row]!r}; deformation must be >= 0 (measure it from the "
                    f"undeformed cell)")
    steps = np.diff(deformation)
    if (steps <= 0).any():
        row = int(np.argmax(steps <= 0)) + 1
        kind = "repeats" if steps[row - 1] == 0 else "decreases to"
        _fail(path, f"column {DEFORMATION_COLUMN!r}, line {line_of_row[row]}: deformation {kind} "
                    f"{table[DEFORMATION_COLUMN].iloc[row]!r} after {table[DEFORMATION_COLUMN].iloc[row - 1]!r}; "
                    f"it must be strictly increasing (sort the rows, merge repeated points, keep the loading "
                    f"branch only)")
    if header["case"] == "compression" and deformation.max() >= 1:
        _fail(path, f"column {DEFORMATION_COLUMN!r}: compression deformation reaches {deformation.max():g}, "
                    f"but plate travel / diameter must be < 1; if these are percentages divide them by 100")
    if force_pN[np.argmax(np.abs(force_pN))] < 0:
        _fail(path, f"column {force_column!r}: the force of largest magnitude is negative; report the force "
                    f"as positive in the loading direction (compressive force for compression, tensile force "
                    f"for tension), as the model does")

    return ExperimentalCurve(name=path.stem, provenance=dict(header), deformation=deformation,
                             force_pN=force_pN, force_sd_pN=force_sd_pN, D_exp_um=d_exp_um,
                             model=header["model"], case=header["case"], path=path)


def validate_experimental_dir(directory) -> list[ExperimentalCurve]:
    """Load every ``*.csv`` in `directory`, sorted by file name.

    A missing or empty directory gives [].  If any file is broken, one ExperimentalCurveError
    lists the problem of every broken file.
    """
    directory = Path(directory)
    if not directory.is_dir():
        return []
    curves, problems = [], []
    for path in sorted(directory.glob("*.csv"), key=lambda p: p.name):
        try:
            curves.append(load_experimental_curve(path))
        except ExperimentalCurveError as err:
            problems.append(str(err))
    if problems:
        raise ExperimentalCurveError(f"{len(problems)} experimental curve file(s) in {directory} are invalid "
                                     f"({_FORMAT_HINT}):\n" + "\n".join(f"  - {p}" for p in problems))
    return curves


def force_scale_to_model(curve: ExperimentalCurve, model_diameter_um: float) -> float:
    """(D / D_exp)^2: the factor that scales the experimental force to the model cell's size."""
    if not (np.isfinite(model_diameter_um) and model_diameter_um > 0):
        raise ValueError(f"model_diameter_um must be a positive number, got {model_diameter_um!r}")
    return (float(model_diameter_um) / curve.D_exp_um) ** 2


def normalised_force_pN(curve: ExperimentalCurve, model_diameter_um: float) -> np.ndarray:
    """Experimental force scaled to the model cell: F_N = F_exp (D / D_exp)^2, pN.

    D is the model cell's diameter, D_exp the experimental one.  At equal stress a force scales
    with the loaded area ~ D^2, so a cell of diameter D would carry F_exp (D / D_exp)^2; the
    model force is compared with F_N unchanged.
    """
    return curve.force_pN * force_scale_to_model(curve, model_diameter_um)


def normalised_force_sd_pN(curve: ExperimentalCurve, model_diameter_um: float) -> np.ndarray | None:
    """Standard deviation scaled like the force, SD (D / D_exp)^2, pN (None without SD column)."""
    if curve.force_sd_pN is None:
        return None
    return curve.force_sd_pN * force_scale_to_model(curve, model_diameter_um)


def _sorted_model_curve(deformation, force_pN) -> tuple[np.ndarray, np.ndarray]:
    """Finite model points sorted by deformation; forces of repeated deformations averaged."""
    d = np.asarray(deformation, dtype=float).ravel()
    f = np.asarray(force_pN, dtype=float).ravel()
    if d.shape != f.shape:
        raise ValueError(f"model deformation ({d.size}) and force ({f.size}) differ in length")
    keep = np.isfinite(d) & np.isfinite(f)
    d, f = d[keep], f[keep]
    unique_d, inverse = np.unique(d, return_inverse=True)
    mean_f = np.bincount(inverse, weights=f, minlength=unique_d.size) / np.bincount(inverse, minlength=unique_d.size)
    return unique_d, mean_f


def score_curve(model_deformation, model_force_pN, curve: ExperimentalCurve, model_diameter_um: float,
                *, relative_error_floor_fraction: float = DEFAULT_RELATIVE_ERROR_FLOOR_FRACTION) -> dict:
    """Compare a model curve with a normalised experimental curve at the experimental points.

    Compared points: the experimental points whose deformation lies in the overlap
    [max(min d_m, min d_e), min(max d_m, max d_e)] of the two ranges; the model force Fm is
    linearly interpolated there, Fe = F_N = F_exp (D / D_exp)^2.  Returned:

    * ``rms_relative_error`` = sqrt(mean(((Fm - Fe) / max(|Fe|, floor))^2)), with
      floor = ``relative_error_floor_fraction`` x max |Fe| over the compared points (default 5 %),
      so points near zero force do not dominate;
    * ``max_abs_error_pN`` = max |Fm - Fe|;
    * ``r_squared`` = 1 - sum((Fe - Fm)^2) / sum((Fe - mean Fe)^2) (NaN if Fe is constant, e.g. one point);
    * ``n_points_compared``, ``deformation_min_compared``, ``deformation_max_compared``,
      ``relative_error_floor_pN``, ``force_scale`` (D / D_exp)^2, ``model_diameter_um``,
      ``D_exp_um``, ``curve``, ``model``, ``case`` and ``reason`` ("" when scored).

    If no experimental point falls in a common range, n_points_compared is 0, the numbers are
    NaN and ``reason`` says why (no exception).
    """
    scale = force_scale_to_model(curve, model_diameter_um)
    result = {"curve": curve.name, "model": curve.model, "case": curve.case, "n_points_compared": 0,
              "deformation_min_compared": math.nan, "deformation_max_compared": math.nan,
              "rms_relative_error": math.nan, "relative_error_floor_pN": math.nan,
              "max_abs_error_pN": math.nan, "r_squared": math.nan, "force_scale": scale,
              "model_diameter_um": float(model_diameter_um), "D_exp_um": curve.D_exp_um, "reason": ""}
    d_model, f_model = _sorted_model_curve(model_deformation, model_force_pN)
    if d_model.size < 2:
        result["reason"] = f"the model curve has {d_model.size} finite point(s); at least 2 are needed"
        return result
    low = max(d_model[0], curve.deformation[0])
    high = min(d_model[-1], curve.deformation[-1])
    inside = (curve.deformation >= low) & (curve.deformation <= high)
    if low > high or not inside.any():
        result["reason"] = (f"no overlap: model deformation {d_model[0]:g}..{d_model[-1]:g}, experimental "
                            f"{curve.deformation[0]:g}..{curve.deformation[-1]:g}"
                            + ("" if low > high else " (no experimental point in the common range)"))
        return result
    d_compared = curve.deformation[inside]
    fe = curve.force_pN[inside] * scale
    fm = np.interp(d_compared, d_model, f_model)
    floor_pN = relative_error_floor_fraction * float(np.max(np.abs(fe)))
    denominator = np.maximum(np.abs(fe), floor_pN)
    error = fm - fe
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(denominator > 0, error / denominator, np.where(error == 0, 0.0, np.inf))
    ss_total = float(np.sum((fe - fe.mean()) ** 2))
    result.update(n_points_compared=int(d_compared.size),
                  deformation_min_compared=float(d_compared[0]), deformation_max_compared=float(d_compared[-1]),
                  rms_relative_error=float(np.sqrt(np.mean(relative ** 2))), relative_error_floor_pN=floor_pN,
                  max_abs_error_pN=float(np.max(np.abs(error))),
                  r_squared=(1.0 - float(np.sum(error ** 2)) / ss_total) if ss_total > 0 else math.nan)
    if ss_total == 0:
        result["reason"] = "R^2 undefined: the compared experimental forces are all equal"
    return result


def model_curve_from_csv(curve_csv_path) -> tuple[np.ndarray, np.ndarray]:
    """(deformation_1, force_pN) of the main load step of our curve.csv.

    Keeps the rows whose ``step`` is compression, stretch or shear (prestress and bonding steps
    are dropped) and whose deformation and force are finite, in file order.
    """
    path = Path(curve_csv_path)
    table = pd.read_csv(path)
    missing = [c for c in ("step", "deformation_1", "force_pN") if c not in table.columns]
    if missing:
        raise ValueError(f"{path}: model curve lacks column(s) {', '.join(missing)}")
    main = table[table["step"].isin(main_load_steps())]
    deformation = pd.to_numeric(main["deformation_1"], errors="coerce").to_numpy(dtype=float)
    force_pN = pd.to_numeric(main["force_pN"], errors="coerce").to_numpy(dtype=float)
    finite = np.isfinite(deformation) & np.isfinite(force_pN)
    if not finite.any():
        raise ValueError(f"{path}: no rows of the main load step ({', '.join(main_load_steps())}) "
                         f"with finite deformation_1 and force_pN")
    return deformation[finite], force_pN[finite]
