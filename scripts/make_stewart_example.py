#!/usr/bin/env python3
"""Writes data/examples/stewart_sps.json: the 6-SPS Gough-Stewart platform of
tests/support/parallel_models.hpp (stewartRobot(true)), legs extending from the design pose."""
import json
import math
import pathlib

LEGS = 6
BASE_R, PLATFORM_R, HEIGHT = 1.0, 0.5, 0.9


def base(i):
    a = math.radians(120 * (i // 2) + (-15 if i % 2 == 0 else 15))
    return [BASE_R * math.cos(a), BASE_R * math.sin(a), 0.0]


def platform_point(i):
    a = math.radians(120 * (i // 2) + (-45 if i % 2 == 0 else 45))
    return [PLATFORM_R * math.cos(a), PLATFORM_R * math.sin(a), 0.0]


def thin_rod(mass, com, direction, length):
    """Mass on the line `direction`, m L^2 / 12 about every axis normal to it, none about it."""
    k = mass * length * length / 12
    u = direction
    i = [[k * ((1 if r == c else 0) - u[r] * u[c]) for c in range(3)] for r in range(3)]
    return {"mass": mass, "com": com,
            "inertia": {"ixx": i[0][0], "iyy": i[1][1], "izz": i[2][2], "ixy": i[0][1], "ixz": i[0][2], "iyz": i[1][2]}}


def main():
    links, joints, driven = [], [], []
    for i in range(LEGS):
        n = str(i + 1)
        b, p = base(i), platform_point(i)
        d = [p[0] - b[0], p[1] - b[1], HEIGHT + p[2] - b[2]]
        l0 = math.sqrt(sum(x * x for x in d))
        w = [x / l0 for x in d]
        links.append(dict(name="cylinder" + n, **thin_rod(1.2, [0.25 * x for x in w], w, 0.5)))
        links.append(dict(name="piston" + n, **thin_rod(0.8, [(l0 - 0.25) * x for x in w], w, 0.5)))
        joints.append({"name": "base" + n, "type": "spherical", "parent": "ground", "child": "cylinder" + n,
                       "origin": {"xyz": b, "rpy": [0, 0, 0]}})
        joints.append({"name": "leg" + n, "type": "prismatic", "parent": "cylinder" + n, "child": "piston" + n,
                       "origin": {"xyz": [0, 0, 0], "rpy": [0, 0, 0]}, "axis": w})
        driven.append({"joint": "leg" + n, "position": 0, "increment": 0.01 * (1 + i % 3) * (-1 if i % 2 else 1),
                       "velocity": 0.05, "acceleration": 0})
    links.append({"name": "platform", "mass": 6.0, "com": [0.01, -0.02, 0.05],
                  "inertia": {"ixx": 0.40, "iyy": 0.38, "izz": 0.70, "ixy": 0.01, "ixz": -0.02, "iyz": 0.015}})
    for i in range(LEGS):
        n = str(i + 1)
        b, p = base(i), platform_point(i)
        d = [p[0] - b[0], p[1] - b[1], HEIGHT + p[2] - b[2]]
        joints.append({"name": "top" + n, "type": "spherical", "parent": "piston" + n, "child": "platform",
                       "origin": {"xyz": d, "rpy": [0, 0, 0]}, "child_origin": {"xyz": p, "rpy": [0, 0, 0]}})
    doc = {
        "mlrobot": 1,
        "name": "6-SPS Gough-Stewart platform",
        "description": ("Six legs from base points on a circle of radius 1 (in pairs at 120 k +- 15 deg) to platform "
                        "points on a circle of radius 0.5 (at 120 k -+ 45 deg), the platform's frame at (0, 0, 0.9) in "
                        "the design pose (q = 0, closed). Leg i: a spherical joint base<i> on the ground, a cylinder, "
                        "a driven prismatic joint leg<i> along the leg, a piston, a spherical joint top<i> on the "
                        "platform. Each leg spins about the line through its balls without moving anything else: six "
                        "idle spins, held by the solver (mlrobot check lists them). Cylinders and pistons are thin "
                        "rods. Written by scripts/make_stewart_example.py; tests/core/test_parallel_robots checks the "
                        "same platform against its closed-form leg lengths."),
        "units": {"length": "m", "angle": "deg"},
        "gravity": [0, 0, -9.81],
        "links": links,
        "joints": joints,
        "points": [{"name": "centre", "link": "platform", "position": [0, 0, 0]}],
        "motion": {"steps": 10, "driven": driven},
        "output": {"directory": "out/stewart_sps"},
    }
    out = pathlib.Path(__file__).resolve().parent.parent / "data" / "examples" / "stewart_sps.json"
    out.write_text(json.dumps(doc, indent=2) + "\n")


if __name__ == "__main__":
    main()
