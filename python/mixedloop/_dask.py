"""Sweeps past one machine: the variants split into parts, each part a sweep on a Dask worker."""
from __future__ import annotations

import math
from typing import Iterable, List, Optional

import numpy as np

from ._results import SweepResult, concatenate_sweeps
from ._runs import Parameters, PathLike, _config_text, expand_parameters


def _sweep_part(text: str, path: str, base_dir: str, paths: List[str], values: np.ndarray,
                keep: List[str], threads: int, first_variant: int) -> SweepResult:
    """One part of a sweep on a worker: its variants' values zipped, numbered from first_variant."""
    from . import _core
    from ._runs import _sweep_result

    columns = [list(map(float, values[:, p])) for p in range(values.shape[1])]
    r = _core.run_sweep_text(text, path, base_dir, paths, columns, "zip", threads, keep, first_variant)
    result = _sweep_result(r)
    # Plain NumPy arrays (not views of the C++ result) travel back to the client.
    for t in result.tables.values():
        t.values = np.array(t.values)
    return result


def dask_sweep(config, parameters: Parameters, combination: str = "grid", client=None,
               parts: Optional[int] = None, threads_per_part: int = 1, keep: Iterable[str] = (),
               base_dir: Optional[PathLike] = None) -> SweepResult:
    """The same result as sweep(), the variants run as ``parts`` Dask tasks on the workers of
    ``client`` (a dask.distributed Client; the default client when None).

    The configuration's text travels with each task; the ``robot`` file it names (a URDF) is read
    on the worker, from ``base_dir`` (the configuration's directory by default), so it must be
    readable there (a shared file system, or the same path on every machine). Each worker needs
    the package installed (``pip install .``). ``parts`` defaults to four per worker thread, so
    that a slow part does not hold the others; each part runs on ``threads_per_part`` threads.
    """
    from dask.distributed import default_client

    client = client if client is not None else default_client()
    text, path, directory = _config_text(config, base_dir)
    paths, values = expand_parameters(parameters, combination)
    variants = values.shape[0]
    if parts is None:
        threads = sum(client.nthreads().values()) or 1
        parts = 4 * threads
    parts = max(1, min(int(parts), variants))
    size = math.ceil(variants / parts)
    keep = list(keep)
    futures = []
    for first in range(0, variants, size):
        futures.append(client.submit(_sweep_part, text, path, directory, paths, values[first:first + size],
                                     keep, threads_per_part, first, pure=False))
    return concatenate_sweeps(client.gather(futures))
