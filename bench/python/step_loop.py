"""The cost of a Python loop over the per-step calls against the same loop in C++.

    .venv/bin/python bench/python/step_loop.py [--steps 10000] [--repeat 5]

Both loops run the thesis robot (data/kulkarni1985/config.json) for the same steps from the same
start: set_driven_state, analyze_kinematics (loop closure, velocities, accelerations),
compute_dynamics and check_dynamics per step, warm-started from the previous step. The driven
increments are divided by the number of steps so that every step stays in the robot's range.
Prints the best of `repeat` timings of each and their ratio (Python / C++), and checks that both
loops ended on the same q and efforts.
"""
import argparse
import pathlib
import time

import numpy as np

import mixedloop as ml

THESIS = pathlib.Path(__file__).resolve().parents[2] / "data" / "kulkarni1985" / "config.json"


def slow_motion(config, steps):
    """The configuration's motion with its increments spread over `steps` steps."""
    scale = config.steps / steps
    return ml.MotionList([ml.DrivenMotion(d.variable, d.position, d.increment * scale, d.velocity, d.acceleration)
                          for d in config.motion])


def start(config):
    data = ml.Data(config.model, config.actuation)
    nv = config.model.nv
    return data, np.array(config.q_start, dtype=np.float64), np.zeros(nv), np.zeros(nv)


def python_loop(config, steps):
    model, task, motion, loads = config.model, config.actuation, config.motion, config.loads
    data, q, qd, qdd = start(config)
    t0 = time.perf_counter()
    for step in range(1, steps + 1):
        ml.set_driven_state(motion, step, q, qd, qdd)
        if not ml.analyze_kinematics(model, task, data, q, qd, qdd):
            raise RuntimeError(f"step {step} did not close")
        ml.compute_dynamics(model, task, data, loads)
        ml.check_dynamics(model, task, data, qd, loads)
    return time.perf_counter() - t0, q, np.array(data.effort)


def cpp_loop(config, steps):
    data, q, qd, qdd = start(config)
    t0 = time.perf_counter()
    done, _ = ml._core._step_loop(config, data, q, qd, qdd, steps)
    elapsed = time.perf_counter() - t0
    if done != steps:
        raise RuntimeError(f"step {done + 1} did not close")
    return elapsed, q, np.array(data.effort)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    config = ml.load_config(str(THESIS))
    config.motion = slow_motion(config, args.steps)
    py = min((python_loop(config, args.steps) for _ in range(args.repeat)), key=lambda r: r[0])
    cpp = min((cpp_loop(config, args.steps) for _ in range(args.repeat)), key=lambda r: r[0])
    if not (np.array_equal(py[1], cpp[1]) and np.array_equal(py[2], cpp[2])):
        raise SystemExit("the loops disagree on the last step's q or efforts")
    print(f"{args.steps} steps of the thesis robot, best of {args.repeat}")
    print(f"  C++ loop    {cpp[0]:.4f} s  {1e6 * cpp[0] / args.steps:.2f} us/step")
    print(f"  Python loop {py[0]:.4f} s  {1e6 * py[0] / args.steps:.2f} us/step")
    print(f"  ratio Python / C++: {py[0] / cpp[0]:.2f}")


if __name__ == "__main__":
    main()
