"""Every key of a lans-train run, as `lans-train --config-schema` prints it (config_schema.json beside
this file, kept equal to the program's output by the `tools_config_schema` test): the tools read the
tasks, the methods (names, labels, each one's own setting), the hyperparameters and the columns of
metrics.csv from it instead of listing them."""

from __future__ import annotations

import functools
import json
import math
import pathlib

SCHEMA = pathlib.Path(__file__).with_name("config_schema.json")


@functools.cache
def fields() -> dict[str, dict]:
    """key -> its schema entry (type, default, min/max, choices, help), every group together."""
    data = json.loads(SCHEMA.read_text())
    return {f["key"]: dict(f, group=group) for group in ("run", "noise", "train") for f in data[group]}


@functools.cache
def methods() -> tuple[dict, ...]:
    """The noise methods in lans-train's order (`lans::noise_methods`): each a dict of name (the `method`
    value), label (the paper's), parameter (the key of its own setting, "" for GRU+SAC) and symbol."""
    return tuple(json.loads(SCHEMA.read_text())["methods"])


@functools.cache
def metrics_columns() -> tuple[str, ...]:
    """The columns of a run's metrics.csv in lans-train's order (`lans::run::metrics_columns`)."""
    return tuple(json.loads(SCHEMA.read_text())["metrics_columns"])


def choices(key: str) -> tuple[str, ...]:
    """The values `key` accepts (the tasks for "env", the methods for "method")."""
    return tuple(fields()[key]["choices"] or ())


def keys(group: str | None = None) -> list[str]:
    """The keys of one group ("run", "noise", "train"), or of all, in the program's order."""
    return [k for k, f in fields().items() if group is None or f["group"] == group]


def problem(key: str, value) -> str | None:
    """Why `key = value` would be refused by lans-train (None if it would not): an unknown key, a value
    of the wrong type, outside its range or not among its choices."""
    f = fields().get(key)
    if f is None:
        return f"is not a lans-train key; known: {', '.join(keys())}"
    kind = f["type"]
    if kind in ("integer", "number"):
        if isinstance(value, bool):
            return f"= {value!r} must be a {kind}"
        if isinstance(value, str):
            try:
                value = int(value) if kind == "integer" else float(value)
            except ValueError:
                return f"= {value!r} must be a {kind}"
        if kind == "integer" and not (isinstance(value, int) or (isinstance(value, float) and value.is_integer())):
            return f"= {value!r} must be an integer"
        x = float(value)
        if not math.isfinite(x):
            return f"= {value!r} must be finite"
        lo, hi = f["min"], f["max"]
        if lo is not None and (x < lo or (x == lo and not f["min_inclusive"])):
            return f"= {value!r} {_range(f)}"
        if hi is not None and (x > hi or (x == hi and not f["max_inclusive"])):
            return f"= {value!r} {_range(f)}"
        return None
    if kind == "boolean":
        return None if isinstance(value, bool) or str(value) in ("true", "false", "1", "0") else \
            f"= {value!r} must be true or false"
    if f["choices"] and str(value) not in f["choices"]:
        return f"= {value!r} is not one of {', '.join(f['choices'])}"
    return None


def _range(f: dict) -> str:
    lo, hi = f["min"], f["max"]
    if lo is not None and hi is not None:
        return (f"must lie in {'[' if f['min_inclusive'] else '('}{lo:g}, {hi:g}"
                f"{']' if f['max_inclusive'] else ')'}")
    if lo is not None:
        return f"must be {'at least' if f['min_inclusive'] else 'above'} {lo:g}"
    return f"must be {'at most' if f['max_inclusive'] else 'below'} {hi:g}"
