"""The speed-up of a sweep from one thread to every core.

    .venv/bin/python bench/python/sweep_threads.py [--variants 10000] [--repeat 3]

Sweeps the thesis robot (data/kulkarni1985/config.json, 5 steps per variant) over a grid of its
first driven rate and the end effector's mass (sqrt(variants) values of each), keeping the
reactions and solver tables, on 1 thread and on every core (os.cpu_count()); prints the best of
`repeat` timings of each and the speed-up, and checks that both gave the same numbers.
"""
import argparse
import math
import os
import pathlib
import time

import numpy as np

import mixedloop as ml

THESIS = pathlib.Path(__file__).resolve().parents[2] / "data" / "kulkarni1985" / "config.json"


def timed_sweep(parameters, threads):
    t0 = time.perf_counter()
    result = ml.sweep(THESIS, parameters, threads=threads, keep=["reactions", "solver"])
    return time.perf_counter() - t0, result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    n = max(1, round(math.sqrt(args.variants)))
    parameters = {"motion.driven[0].velocity": np.linspace(5, 15, n), "links[7].mass": np.linspace(5, 15, n)}
    cores = os.cpu_count() or 1
    one = min((timed_sweep(parameters, 1) for _ in range(args.repeat)), key=lambda r: r[0])
    every = min((timed_sweep(parameters, cores) for _ in range(args.repeat)), key=lambda r: r[0])
    for name in ("reactions", "solver"):
        if not np.array_equal(one[1][name].values, every[1][name].values, equal_nan=True):
            raise SystemExit(f"{name}: 1 thread and {cores} threads disagree")
    failed = int((~one[1].ok).sum())
    print(f"{one[1].variants} variants x {one[1].steps} steps of the thesis robot ({failed} failed), best of {args.repeat}")
    print(f"  1 thread   {one[0]:.3f} s  {1e6 * one[0] / one[1].variants:.1f} us/variant")
    print(f"  {cores} threads  {every[0]:.3f} s  {1e6 * every[0] / one[1].variants:.1f} us/variant")
    print(f"  speed-up: {one[0] / every[0]:.2f}")


if __name__ == "__main__":
    main()
