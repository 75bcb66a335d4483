"""The results of runs and sweeps as NumPy arrays (and pandas DataFrames), apart from the C++ objects.

Everything here is plain Python and NumPy, so that results pickle (a Dask worker sends them back)
and outlive the C++ objects they were copied or viewed from.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np


@dataclass
class Table:
    """One step table of a run (or of every variant of a sweep), as the CSV file of that name.

    ``values`` holds the numbers: shape (steps, rows, columns) for a run, (variants, steps, rows,
    columns) for a sweep; NaN where the CSV field is empty (``present`` is False there) and on the
    steps a run did not complete. ``labels[r]`` are the label fields of row r (e.g. ``("J2",
    "theta")`` for the joints table), ``columns`` the number columns (e.g. ``["q", "qd", "qdd"]``).
    With ``output.every`` n, held step i (from 0) is run step ``1 + i * n`` (``every``; ``steps``
    gives the run step of each).
    """

    name: str
    label_columns: List[str]
    labels: List[Tuple[str, ...]]
    columns: List[str]
    integer_columns: List[bool]
    present: np.ndarray
    values: np.ndarray
    every: int = 1
    start_time: float = 0.0
    time_step: float = 0.0  # a run on a trajectory: the tables' time column (0: none)
    # Per number column: [] or the texts its integer values stand for (the solver table's note).
    codes: List[List[str]] = field(default_factory=list)

    @property
    def steps(self) -> np.ndarray:
        """The run step of each held step: 1, 1 + every, 1 + 2 every, ..."""
        return 1 + np.arange(self.values.shape[-3]) * self.every

    @property
    def rows(self) -> int:
        """Rows per step."""
        return len(self.labels)

    def row(self, *labels: str) -> int:
        """The index of the row whose label fields start with ``labels`` (KeyError if none)."""
        for r, lab in enumerate(self.labels):
            if tuple(lab[: len(labels)]) == tuple(labels):
                return r
        raise KeyError(f"{self.name} table: no row {labels!r}")

    def column(self, name: str) -> np.ndarray:
        """The numbers of one column, shape values.shape[:-1] (a view)."""
        try:
            c = self.columns.index(name)
        except ValueError:
            raise KeyError(f"{self.name} table: no column {name!r} (columns: {', '.join(self.columns)})") from None
        return self.values[..., c]

    def frame(self, variant_columns: Optional[Dict[str, np.ndarray]] = None):
        """A pandas DataFrame in the CSV file's long form: ``step``, the label columns, the number
        columns (integer columns as pandas' nullable Int64), one row per step and table row.

        For a sweep, the first columns are ``variant`` and each parameter (``variant_columns``).
        """
        import pandas as pd

        if self.values.ndim == 3:
            v = self.values[np.newaxis]
        else:
            v = self.values
        variants, steps, rows, cols = v.shape
        n = variants * steps * rows
        data: Dict[str, object] = {}
        if variant_columns is not None:
            variant = np.repeat(np.arange(variants), steps * rows)
            data["variant"] = variant
            for name, col in variant_columns.items():
                data[name] = np.asarray(col)[variant]
        step = 1 + np.arange(steps) * self.every
        data["step"] = np.tile(np.repeat(step, rows), variants)
        if self.time_step > 0:
            data["time"] = np.tile(np.repeat(self.start_time + (step - 1) * self.time_step, rows), variants)
        for i, name in enumerate(self.label_columns):
            data[name] = np.tile(np.array([lab[i] for lab in self.labels], dtype=object), variants * steps)
        flat = v.reshape(n, cols)
        for c, name in enumerate(self.columns):
            if self.codes and self.codes[c]:
                missing = np.isnan(flat[:, c])
                # As pandas reads the CSV: the empty text is a missing value (NaN).
                texts = np.array([t if t else np.nan for t in self.codes[c]] + [np.nan], dtype=object)
                data[name] = texts[np.where(missing, len(self.codes[c]), flat[:, c]).astype(np.int64)]
            elif self.integer_columns[c]:
                missing = np.isnan(flat[:, c])
                data[name] = pd.arrays.IntegerArray(np.where(missing, 0, flat[:, c]).astype(np.int64), missing)
            else:
                data[name] = flat[:, c]
        return pd.DataFrame(data)


def table_from_core(array, shape_prefix: Sequence[int], copy: bool) -> Table:
    """A Table from a mixedloop._core.TableArray, its values reshaped to shape_prefix + (rows, cols)."""
    layout = array.layout
    nl = len(layout.label_columns)
    flat = list(layout.labels)
    labels = [tuple(flat[r * nl:(r + 1) * nl]) for r in range(layout.rows)]
    values = array.values  # a read-only view of the C++ memory, (steps, rows, cols)
    if copy:
        values = np.array(values)
    values = values.reshape(tuple(shape_prefix) + (layout.rows, layout.columns))
    return Table(layout.name, list(layout.label_columns), labels, list(layout.number_columns),
                 list(layout.integer_columns), np.array(layout.present), values, array.every,
                 array.start_time, array.time_step, [list(c) for c in layout.codes])


@dataclass
class Outcome:
    """How a run or one variant of a sweep ended.

    ``status`` is ``"ok"``, ``"numerical"`` (a dead point or no convergence on ``failed_step``),
    ``"invalid input"`` (a variant's values refused as the file would be) or ``"internal"``.
    ``message`` is what ``mlrobot`` prints after ``mlrobot: error:``.
    """

    status: str
    steps_completed: int
    failed_step: int = 0
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def _kept_table(self, name: str) -> Table:
    """result[name]: the kept table of that name (KeyError naming the kept ones)."""
    try:
        return self.tables[name]
    except KeyError:
        raise KeyError(f"no table {name!r} kept (kept: {', '.join(self.tables)})") from None


@dataclass
class RunResult:
    """A run kept in memory: its outcome and its tables (by name: joints, points, links,
    reactions, solver), as ``mlrobot run`` writes them."""

    outcome: Outcome
    steps: int
    tables: Dict[str, Table] = field(default_factory=dict)

    __getitem__ = _kept_table

    def frame(self, name: str):
        """The table ``name`` as a pandas DataFrame with the CSV file's columns."""
        return self[name].frame()

    def frames(self) -> Dict[str, object]:
        """Every kept table as a DataFrame."""
        return {name: t.frame() for name, t in self.tables.items()}


@dataclass
class SweepResult:
    """Every variant of a sweep: the parameter values (variants, parameters), each variant's
    Outcome, and the tables stacked, values (variants, steps, rows, columns), NaN on the steps a
    variant did not complete."""

    parameter_paths: List[str]
    parameter_values: np.ndarray
    outcomes: List[Outcome]
    steps: int
    tables: Dict[str, Table] = field(default_factory=dict)

    @property
    def variants(self) -> int:
        return len(self.outcomes)

    @property
    def ok(self) -> np.ndarray:
        """Per variant: whether it completed every step."""
        return np.array([o.ok for o in self.outcomes], dtype=bool)

    __getitem__ = _kept_table

    def frame(self, name: str):
        """The stacked table as one DataFrame: ``variant``, one column per parameter, then the
        CSV file's columns."""
        cols = {p: self.parameter_values[:, i] for i, p in enumerate(self.parameter_paths)}
        return self[name].frame(cols)

    def summary(self):
        """One row per variant: the parameters, status, steps completed, failed step, message."""
        import pandas as pd

        data: Dict[str, object] = {"variant": np.arange(self.variants)}
        for i, p in enumerate(self.parameter_paths):
            data[p] = self.parameter_values[:, i]
        data["status"] = [o.status for o in self.outcomes]
        data["steps"] = [o.steps_completed for o in self.outcomes]
        data["failed_step"] = [o.failed_step for o in self.outcomes]
        data["message"] = [o.message for o in self.outcomes]
        return pd.DataFrame(data)


def concatenate_sweeps(parts: Sequence[SweepResult]) -> SweepResult:
    """The parts of one sweep (consecutive variants, as dask_sweep splits it) as one SweepResult."""
    if not parts:
        raise ValueError("concatenate_sweeps: no part")
    first = parts[0]
    tables = {}
    for name, t in first.tables.items():
        values = np.concatenate([p.tables[name].values for p in parts], axis=0)
        tables[name] = Table(t.name, t.label_columns, t.labels, t.columns, t.integer_columns, t.present, values,
                             codes=t.codes)
    return SweepResult(list(first.parameter_paths),
                       np.concatenate([p.parameter_values for p in parts], axis=0),
                       [o for p in parts for o in p.outcomes], first.steps, tables)
