"""Targets a user gives Snakemake, checked before any job: a mistyped model, case or variant, a
path under another config's results root, or a run's file given as a config file, each named
with the way out (Snakemake alone says only "No rule to produce" or reads the file as config).
"""
from __future__ import annotations

import os

import yaml

from endopipe.job.cases import cases_by_model
from endopipe.names import VARIANTS

#: files of a run folder or a results tree that are targets, never config files
RESULT_FILE_NAMES = ("status.json", "summary.json", "summary.csv", "run_status.csv", "validation.csv",
                     "curve.csv", "index.html", "check.txt")
#: what a results tree holds at its top
TREE_ENTRIES = ("runs", "topology", "meshes", "studies", "report", "logs", "summary.csv", "run_status.csv",
                "validation.csv", "check.txt", "config.resolved.yaml")


def configfile_problems(configfiles) -> list[str]:
    """A --configfile that is a run's or a tree's output (by name, or a JSON/YAML mapping with a
    run's keys model, case, variant): it was meant as a target placed after --configfile."""
    problems = []
    for path in configfiles:
        name = os.path.basename(str(path))
        looks = name in RESULT_FILE_NAMES
        if not looks and name.endswith((".json", ".yaml", ".yml")) and os.path.isfile(path):
            try:
                data = yaml.safe_load(open(path).read())
            except yaml.YAMLError:
                data = None
            looks = isinstance(data, dict) and {"model", "case", "variant"} <= set(data)
        if looks:
            problems.append(f"--configfile {path}: this looks like a target (a run's or a results tree's file), not a "
                            f"config file: put targets before --configfile, e.g. snakemake -j2 {path} --configfile "
                            "config/ci.yaml (--configfile takes every argument after it)")
    return problems


def target_problems(targets, results_root: str, trees, rule_names) -> list[str]:
    """Targets that name no rule and no output of this config: a path outside every results tree
    of the config (with its results_root named), or a run path whose model, case or variant does
    not exist (with the valid ones listed).  `trees`: every results tree of the config (the main
    one and the study points')."""
    problems = []
    trees = sorted(set(trees), key=len, reverse=True)
    for target in targets:
        target = str(target).rstrip("/")
        if target in rule_names:
            continue
        if "/" not in target and "." not in target:
            problems.append(f"target {target!r}: no such rule; the rules: {', '.join(sorted(rule_names))}")
            continue
        tree = next((t for t in trees if target == t or target.startswith(t + "/")), None)
        if tree is None:
            problems.append(f"target {target}: not under this config's results_root ({results_root}/); a path "
                            f"of this config starts with {results_root}/ (e.g. {results_root}/summary.csv, "
                            f"{results_root}/runs/suspended/tension/hybrid/status.json)")
            continue
        parts = target[len(tree):].strip("/").split("/")
        if parts[0] and parts[0] not in TREE_ENTRIES:
            problems.append(f"target {target}: {tree}/ holds no {parts[0]!r} (its entries: {', '.join(TREE_ENTRIES)}); "
                            f"if {tree}/{parts[0]} is another config's results_root, give that config "
                            f"(e.g. results/ci: --configfile config/ci.yaml)")
            continue
        if parts[0] != "runs" or len(parts) < 2:
            continue
        model = parts[1]
        cases = cases_by_model()
        if model not in cases:
            problems.append(f"target {target}: no model {model!r}; the models: {', '.join(cases)}")
            continue
        if len(parts) >= 3 and parts[2] not in cases[model]:
            problems.append(f"target {target}: model {model} has no case {parts[2]!r}; its cases: "
                            f"{', '.join(cases[model])}")
            continue
        if len(parts) >= 4 and parts[3] not in VARIANTS:
            problems.append(f"target {target}: no variant {parts[3]!r}; the variants: {', '.join(VARIANTS)}")
            continue
        if len(parts) < 5:
            problems.append(f"target {target}: a run folder is not a target; give its status.json, e.g. "
                            f"{'/'.join([tree, *parts[:4]] if len(parts) == 4 else [tree, 'runs', model, cases[model][0], 'hybrid'])}/status.json")
    return problems
