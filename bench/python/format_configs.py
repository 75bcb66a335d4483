"""Writes the run configurations of bench/time_formats.sh and bench/count_formats.sh.

The thesis robot as mixedloop_bench_cli runs it (STEPS fine steps, inertial data and gravity
added, every table) three times: as CSV, as .npy, and as .npy without the self-checks
(solver.checks 0), to OUT/csv.json, OUT/npy.json and OUT/npy-nochecks.json, each writing its
tables below OUT/<name>.

    python3 format_configs.py CONFIG OUT STEPS
"""
import json
import sys


def main(src, out, steps):
    with open(src) as f:
        c = json.load(f)
    c["motion"]["steps"] = steps
    for d in c["motion"]["driven"]:
        d["increment"] = d["increment"] * 1e-4
    for link in c["links"]:
        link.update(mass=10.0, com=[-2.0, 0.0, 0.0],
                    inertia=dict(ixx=0.0, iyy=0.0, izz=1.0, ixy=0.0, ixz=0.0, iyz=0.0))
    c["gravity"] = [0.0, 32.2, 0.0]
    for name, fmt, checks in (("csv", "csv", 1), ("npy", "npy", 1), ("npy-nochecks", "npy", 0)):
        c["output"] = {"directory": f"{out}/{name}", "format": fmt}
        c["solver"] = {"checks": checks}
        with open(f"{out}/{name}.json", "w") as f:
            json.dump(c, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
