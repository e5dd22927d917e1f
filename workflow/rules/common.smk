# Shared helpers: validate the config at parse time, derive the targets, hand the resolved
# config to the jobs.  No science here: every rule calls the `endopipe` command line.
import json

import endopipe
from snakemake.exceptions import WorkflowError

from endopipe.config import ConfigError, validate_config, write_config

try:
    CFG = validate_config(config, source="the Snakemake config (configfile + --config)")
except ConfigError as exc:
    raise WorkflowError(f"{exc}\nFix the key(s) above in config/config.yaml or in --config.") from None

MODELS = CFG["models"]
VERSION = endopipe.__version__
# The jobs read the resolved config (every default filled) from this file.  It is written by
# `onstart` (not in a dry run); its path is constant so the shell commands never change with
# the config.  Reruns on a config change come from each rule's `params`, which hold only the
# sections that rule reads.
RESOLVED_CONFIG = "results/config.resolved.yaml"

wildcard_constraints:
    model="|".join(["suspended", "adherent", "flat", "dome"]),
    case="compression|tension|shear",
    variant="hybrid|no_AF|no_MT|no_IF|no_CSK",


def config_of(*sections):
    """Params function: the config a rule reads for one model, as compact sorted JSON.

    Holds that model's geometry (the dome's includes the flat one it is built on) and the
    named top-level `sections`, so changing another model or section does not rerun the rule.
    """

    def params(wildcards):
        shapes = ["flat", "dome"] if wildcards.model == "dome" else [wildcards.model]
        picked = {"geometry": {m: CFG["geometry"][m] for m in shapes}}
        picked.update({k: CFG[k] for k in sections})
        return json.dumps(picked, sort_keys=True, separators=(",", ":"))

    return params


# load cases of each model (as endopipe.loadcases.CASES, without importing numpy here)
CASES = {"suspended": ["compression", "tension"], "adherent": ["compression"],
         "flat": ["compression", "shear"], "dome": ["shear"]}


def run_summaries():
    """summary.json of every enabled (model, case, variant) job of the config."""
    out = []
    for model in MODELS:
        for case in CASES[model]:
            spec = CFG["cases"][model][case]
            if spec["enabled"]:
                out += [f"results/runs/{model}/{case}/{variant}/summary.json" for variant in spec["variants"]]
    return out


def shear_reference(wildcards):
    """dome/shear applies the flat model's (hybrid) shear force."""
    if wildcards.model == "dome":
        return {"shear_reference": "results/runs/flat/shear/hybrid/summary.json"}
    return {}


def all_targets():
    """Every final output for the models in config["models"]."""
    targets = [
        *expand("results/topology/{model}.{ext}", model=MODELS, ext=["json", "png"]),
        *expand("results/meshes/{model}{suffix}", model=MODELS, suffix=[".vtu", ".npz", "_quality.json"]),
        "results/meshes/quality.csv",
        "results/topology/counts.csv",
    ]
    return targets


onstart:
    write_config(CFG, RESOLVED_CONFIG, header=f"resolved by endopipe {VERSION}; written at the start of each run")
