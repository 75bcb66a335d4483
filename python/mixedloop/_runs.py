"""Whole runs and sweeps from Python: run(), run_many(), sweep()."""
from __future__ import annotations

import itertools
import json
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._results import Outcome, RunResult, SweepResult, table_from_core

PathLike = Union[str, "os.PathLike[str]"]
Parameters = Union[Mapping[str, Sequence[float]], Sequence[Tuple[str, Sequence[float]]]]

_STATUS = {
    _core.VariantOutcome.Kind.OK: "ok",
    _core.VariantOutcome.Kind.NUMERICAL: "numerical",
    _core.VariantOutcome.Kind.INVALID_INPUT: "invalid input",
    _core.VariantOutcome.Kind.INTERNAL: "internal",
}


class NumericalError(RuntimeError):
    """A run stopped on a step whose loops did not close (a dead point, no convergence) or whose
    results are not finite (the inputs overflow double precision).

    ``step`` is the failed step, ``status`` the SolveStatus (OK when the loops closed but a result
    is not finite), ``quantity`` the first result that is not finite ("" otherwise), ``result``
    the RunResult with the steps completed before it; ``str()`` is the message ``mlrobot run``
    prints.
    """

    def __init__(self, message: str, step: int, status, result: "RunResult", quantity: str = ""):
        super().__init__(message)
        self.step = step
        self.status = status
        self.quantity = quantity
        self.result = result


def _config(config) -> "_core.RunConfig":
    if isinstance(config, _core.RunConfig):
        return config
    if isinstance(config, (str, os.PathLike)):
        return _core.load_config(os.fspath(config))
    raise TypeError(f"expected a RunConfig or the path of a run configuration, got {type(config).__name__}")


def run(config, keep: Iterable[str] = (), check: bool = True) -> RunResult:
    """Runs every step of a run configuration as ``mlrobot run`` does, the tables kept in memory.

    ``config`` is a path or a RunConfig (load_config); ``keep`` names the tables kept ("joints",
    "points", "links", "reactions", "solver"; when empty, those of ``output.tables``, all if it is
    not given). The steps are those the CSV files hold (every ``output.every``-th; ``Table.steps``
    gives their numbers), and the numbers are those of the files, bit for bit. Raises InputError as the CLI does (a bad file, a mobility failure) and,
    with ``check``, NumericalError on a failed step (its ``result`` holds the completed steps);
    without ``check`` the failure is only in ``result.outcome``. The GIL is released meanwhile.
    """
    c = _config(config)
    keep = list(keep)
    arrays = _core.run_in_memory(c, keep)
    result = _run_result(arrays, c, keep)
    out = arrays.outcome
    if check and not out.ok:
        raise NumericalError(result.outcome.message, out.failed_step, out.failure.status, result, out.non_finite)
    return result


TABLES = ("joints", "points", "links", "reactions", "solver")


def _run_result(arrays, config, keep: List[str]) -> RunResult:
    out = arrays.outcome
    # As mlrobot prints it: the configuration, then what failed.
    message = f"{config.path}: {out.message}" if out.message else ""
    outcome = Outcome("ok" if out.ok else "numerical", out.steps_completed, out.failed_step, message)
    tables = {}
    for name in keep or list(config.output_tables) or TABLES:
        t = arrays.table(name)
        # A view of the C++ arrays, kept alive by the view (no copy); no rows if no step completed.
        tables[name] = table_from_core(t, (t.steps,), copy=False)
    return RunResult(outcome, config.steps, tables)


def run_many(configs: Sequence, keep: Iterable[str] = (), threads: int = 0) -> List[RunResult]:
    """Runs several configurations (paths or RunConfig) at once on ``threads`` threads (0: every
    core), the GIL released while each runs. A numerical failure is in its result's outcome; a bad
    file raises InputError naming it."""
    loaded = [_config(c) for c in configs]
    keep = list(keep)
    workers = threads if threads > 0 else (os.cpu_count() or 1)
    with ThreadPoolExecutor(max_workers=max(1, min(workers, len(loaded) or 1))) as pool:
        return list(pool.map(lambda c: run(c, keep, check=False), loaded))


def _parameter_lists(parameters: Parameters) -> Tuple[List[str], List[List[float]]]:
    items = list(parameters.items()) if isinstance(parameters, Mapping) else list(parameters)
    if not items:
        raise ValueError("sweep: no parameter")
    paths = [str(p) for p, _ in items]
    values = [[float(x) for x in np.asarray(v, dtype=float).ravel()] for _, v in items]
    return paths, values


def expand_parameters(parameters: Parameters, combination: str = "grid") -> Tuple[List[str], np.ndarray]:
    """The parameter paths and every variant's values (variants, parameters), in the order the
    sweep runs them: "grid" takes every combination, the last parameter varying fastest; "zip"
    takes value i of every parameter."""
    paths, values = _parameter_lists(parameters)
    if combination == "grid":
        rows = list(itertools.product(*values))
    elif combination == "zip":
        n = len(values[0])
        for p, v in zip(paths, values):
            if len(v) != n:
                raise ValueError(f"sweep: zip takes the same number of each parameter's values: "
                                 f"'{p}' has {len(v)}, '{paths[0]}' has {n}")
        rows = list(zip(*values))
    else:
        raise ValueError(f"sweep: combination '{combination}': expected 'grid' or 'zip'")
    return paths, np.array(rows, dtype=float).reshape(len(rows), len(paths))


def _config_text(config, base_dir: Optional[PathLike]) -> Tuple[str, str, str]:
    """(JSON text, the name in messages, the directory that resolves `robot`)."""
    if isinstance(config, Mapping):
        return json.dumps(config), "<config>", os.fspath(base_dir) if base_dir is not None else os.getcwd()
    if isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        text = _core.read_config_text(path)  # bounded as load_config reads: a regular file, a size limit
        directory = os.fspath(base_dir) if base_dir is not None else os.path.dirname(path)
        return text, path, directory
    raise TypeError(f"expected the path of a run configuration or its JSON object, got {type(config).__name__}")


def sweep(config, parameters: Parameters, combination: str = "grid", threads: int = 0,
          keep: Iterable[str] = (), base_dir: Optional[PathLike] = None,
          first_variant: int = 0) -> SweepResult:
    """Runs many variants of one configuration on ``threads`` threads (0: every core), the GIL
    released, one Model shared and a Data per thread.

    ``config`` is a path or the configuration's JSON object (a dict; ``base_dir`` then resolves
    ``robot``, the working directory by default). ``parameters`` maps key paths of numbers in the
    configuration, as the error messages name them ("motion.driven[0].velocity",
    "loads[0].force[1]", "links[2].mass", "joints[1].dh.a"), to their values, in the
    configuration's units; ``combination`` is "grid" or "zip" (expand_parameters). A failing
    variant (a dead point, values the file checks refuse) is reported in its Outcome and does not
    stop the others. Raises InputError for a bad configuration or a path that names no number.
    """
    text, path, directory = _config_text(config, base_dir)
    paths, values = _parameter_lists(parameters)
    r = _core.run_sweep_text(text, path, directory, paths, values, combination, threads, list(keep),
                             first_variant)
    return _sweep_result(r)


def _sweep_result(r) -> SweepResult:
    outcomes = [Outcome(_STATUS[o.kind], o.steps_completed, o.failed_step, o.message) for o in r.outcomes]
    tables = {}
    for name in TABLES:
        t = r.table(name)
        if t.steps:  # a table the sweep kept
            tables[name] = table_from_core(t, (r.variants, r.steps), copy=False)
    values = np.array(r.parameter_values).reshape(r.variants, len(r.parameter_paths))
    return SweepResult(list(r.parameter_paths), values, outcomes, r.steps, tables)
