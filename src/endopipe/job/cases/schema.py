"""The config keys of the load cases, `cases.<model>.<case>`, from the fragments beside the case
modules.

Each case module's `<module>.schema.yaml` (`LoadCase.schema_file`) gives, per model it applies
to, the case's description and its own keys; `common.schema.yaml` gives the keys every case has
(enabled, variants, prestress_increments, n_increments, solver), and a fragment may change any of
their fields (e.g. the shear's `variants` default [hybrid]).  So each default is written once, in
the file next to the code that reads it.  A case's `solver` takes the keys of the top-level
`solver` section, without their defaults (an empty one changes nothing).
`endopipe.config.schema` inserts the result into the config schema under `cases`.
"""
from __future__ import annotations

import copy
import functools
from pathlib import Path

import yaml

from endopipe.job.cases import cases_by_model, case_module, load_case

COMMON_SCHEMA = Path(__file__).with_name("common.schema.yaml")


@functools.lru_cache(maxsize=None)
def _parsed(path: Path) -> dict:
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f) or {}


def _read(path: Path) -> dict:
    """The YAML file at `path`, parsed once per process (the common keys serve every case, a
    two-model fragment both models); a fresh copy each call, so no two cases share an object."""
    return copy.deepcopy(_parsed(path))


def fragment_path(model: str, case: str) -> Path:
    """The schema fragment of `case` on `model`: `schema_file` beside its module."""
    spec = load_case(model, case)
    module_file = Path(case_module(model, case).__file__)
    if not spec.schema_file:
        raise ValueError(f"load case {model}/{case} ({module_file.name}): no schema_file; give the name of the "
                         "fragment beside the module, e.g. schema_file='my_case.schema.yaml'")
    return module_file.with_name(spec.schema_file)


def _without_defaults(properties: dict) -> dict:
    """`properties` (a schema's) with every `default` removed, so that a key left out stays out."""
    return {key: {k: v for k, v in field.items() if k != "default"} for key, field in properties.items()}


def case_schema(model: str, case: str, solver_properties: dict | None = None) -> dict:
    """The JSON Schema of `cases.<model>.<case>`: the common keys, merged with the fragment's;
    `solver_properties` (the top-level solver section's) become the keys of the case's `solver`."""
    path = fragment_path(model, case)
    fragment = _read(path)
    if model not in fragment:
        raise ValueError(f"{path.name}: no entry for model {model!r}; it has {', '.join(fragment) or 'none'}")
    own = fragment[model]
    props = own.get("properties") or {}
    common = _read(COMMON_SCHEMA)
    merged = {key: {**field, **(props.get(key) or {})} for key, field in common.items()}
    merged.update({key: field for key, field in props.items() if key not in common})
    if solver_properties is not None:
        merged["solver"] = {**merged["solver"], "additionalProperties": False, "x-overrides": "solver",
                            "properties": _without_defaults(solver_properties)}
    return {"description": own["description"], "type": "object", "additionalProperties": False,
            "properties": merged}


def cases_schema(models_schema: dict, solver_properties: dict | None = None) -> dict:
    """`models_schema` (the config schema's `cases.properties`: one object per model, with its
    description) with every registered case's schema filled in (`case_schema`)."""
    out = {}
    for model, names in cases_by_model().items():
        entry = dict(models_schema.get(model) or {"description": f"{model} cell.", "type": "object",
                                                   "additionalProperties": False})
        own = {c: case_schema(model, c, solver_properties) for c in names}
        entry["properties"] = {**(entry.get("properties") or {}), **own}
        out[model] = entry
    return out
