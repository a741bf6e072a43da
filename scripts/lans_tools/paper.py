"""The paper's Table 1 (paper_table1.csv beside this module), keyed by lans-train's task and method names."""

from __future__ import annotations

import csv
import pathlib

from . import schema

DATA = pathlib.Path(__file__).with_name("paper_table1.csv")
# The paper's names of lans-train's methods, as the program lists them (lans::noise_methods).
METHOD_LABELS = {m["name"]: m["label"] for m in schema.methods()}
TASK_LABELS = {"async-halfcheetah": "Async-HalfCheetah", "async-hopper": "Async-Hopper",
               "async-walker2d": "Async-Walker2d", "async-ant": "Async-Ant", "async-reacher": "Async-Reacher",
               "point-mass": "point mass"}


def table1(path=DATA) -> dict[tuple[str, str], tuple[float, float]]:
    """(task, method) -> (mean, spread) of the paper's Table 1, in return units."""
    with open(path, newline="") as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        return {(r["task"], r["method"]): (float(r["mean"]), float(r["spread"])) for r in rows}


# Tasks whose return cannot be positive: Reacher's reward is minus the fingertip's distance to the target
# minus a control cost. The paper's Reacher entries for DAE (0.0) and GAUSSNOISE (1.1) are therefore no
# return a run can have (docs/paper-readings.md §16).
NEVER_POSITIVE = frozenset({"async-reacher"})


def matchable(task: str, mean: float) -> bool:
    """Whether a Table 1 mean of `task` is a return a run could have: not at or above 0 on a task whose
    return is never positive (0 itself would need the fingertip on the target from the first step)."""
    return not (task in NEVER_POSITIVE and mean >= 0)


def method_label(method: str) -> str:
    """The paper's name of a method (LANS, GRU+SAC, DAE, GAUSSNOISE; the paper sets it in small capitals)."""
    return METHOD_LABELS.get(method, method)


def task_label(task: str) -> str:
    """The paper's name of a task."""
    return TASK_LABELS.get(task, task)
