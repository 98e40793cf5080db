"""A task's declared columns: per-row task variables, metrics, reward terms, observations.

One declaration per task (in its module under `parafoil_env/envs/tasks/`) gives
the compiled kernel its column indices (namedtuples of ints, which numba folds
as constants), the `info` keys, the observation scaling and the docstring
tables. Nothing outside a task reads its columns by number.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

OBS_BOUND = 5.0          # every observation entry is clipped to +/- this


@dataclass(frozen=True)
class Column:
    """A named per-row value: a task variable or a metric (an `info` key)."""

    name: str
    meaning: str


@dataclass(frozen=True)
class Term:
    """An unweighted reward term and its default weight (`info["reward_<name>"]` is weighted)."""

    name: str
    weight: float
    meaning: str


@dataclass(frozen=True)
class Obs:
    """One observation entry: (value - offset) / scale, clipped to +/- OBS_BOUND.

    `value` names the physical quantity in `units`; `scale_text` is how the
    scale reads in the documentation (default: the number)."""

    name: str
    value: str
    units: str
    scale: float = 1.0
    offset: float = 0.0
    scale_text: str | None = None

    def expression(self):
        v = f"({self.value} - {self.offset:g})" if self.offset else self.value
        if self.scale == 1.0 and self.scale_text is None:
            return v
        return f"{v} / {self.scale_text or f'{self.scale:g}'}"


def _index(kind, columns):
    names = [c.name for c in columns]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate {kind} names in {names}")
    return namedtuple(kind, names)(*range(len(names)))


class Schema:
    """The declared columns of one task (`tasks.base.task_schema` puts the common observations first)."""

    def __init__(self, task_vars, metrics, terms, obs):
        self.task_vars = tuple(task_vars)
        self.metrics = tuple(metrics)
        self.terms = tuple(terms)
        self.obs = tuple(obs)
        self.T = _index("TaskVars", self.task_vars)
        self.M = _index("Metrics", self.metrics)
        self.R = _index("Terms", self.terms)
        self.O = _index("Observations", self.obs)
        self.obs_scale = np.array([o.scale for o in self.obs])
        self.obs_offset = np.array([o.offset for o in self.obs])

    def kernel_constants(self):
        """(T, M, R, O, obs_scale, obs_offset): the column indices of the task variables, metrics,
        reward terms and observations, and the observation scaling, as a kernel reads them."""
        return self.T, self.M, self.R, self.O, self.obs_scale, self.obs_offset

    @property
    def metric_names(self):
        return tuple(c.name for c in self.metrics)

    @property
    def term_names(self):
        return tuple(t.name for t in self.terms)

    @property
    def default_weights(self):
        return {t.name: t.weight for t in self.terms}

    def obs_table(self, indent="    "):
        """Markdown rows: index, name, scaled expression, meaning."""
        rows = [f"{indent}| index | name | observation | units of the value |", f"{indent}|---|---|---|---|"]
        rows += [f"{indent}| {i} | `{o.name}` | {o.expression()} | {o.units} |" for i, o in enumerate(self.obs)]
        return "\n".join(rows)

    def column_table(self, kind, indent="    "):
        """Markdown rows of the task variables, metrics or reward terms."""
        columns = {"task": self.task_vars, "metrics": self.metrics, "terms": self.terms}[kind]
        if kind == "terms":
            rows = [f"{indent}| term | default weight | meaning |", f"{indent}|---|---:|---|"]
            return "\n".join(rows + [f"{indent}| `{t.name}` | {t.weight:g} | {t.meaning} |" for t in columns])
        rows = [f"{indent}| name | meaning |", f"{indent}|---|---|"]
        return "\n".join(rows + [f"{indent}| `{c.name}` | {c.meaning} |" for c in columns])
