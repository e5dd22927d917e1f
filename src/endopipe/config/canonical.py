"""A config as text: canonical JSON (numbers compared by value) and its digest, which decide
when a job reruns, and the YAML dump written beside each results tree."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import yaml

from endopipe.atomic import write_text


def _numbers_as_float(value):
    if isinstance(value, dict):
        return {str(k): _numbers_as_float(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_numbers_as_float(v) for v in value]
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def canonical_json(value) -> str:
    """Compact JSON with sorted keys, numbers compared by value (170 and 170.0 give the same text)."""
    return json.dumps(_numbers_as_float(value), sort_keys=True, separators=(",", ":"), default=str)


def config_digest(value, length: int = 12) -> str:
    """The first `length` hex characters of the sha256 of `canonical_json(value)`."""
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()[:length]


def dump_config(cfg: dict) -> str:
    """The config as YAML, in the schema's key order."""
    return yaml.safe_dump(cfg, sort_keys=False, default_flow_style=False)


def write_config(cfg: dict, path, header: str = "") -> None:
    """Write `cfg` as YAML to `path`, leaving the file untouched when its text is unchanged."""
    path = Path(path)
    text = "".join(f"# {line}\n" for line in header.splitlines()) + dump_config(cfg)
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, text)
