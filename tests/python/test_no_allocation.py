"""Measurement: the per-step calls allocate nothing after warm-up.

A small C library, compiled here and loaded with LD_PRELOAD into a Python subprocess, counts the
calls of malloc, calloc, realloc, posix_memalign, aligned_alloc and memalign while switched on
(forwarding to glibc's __libc_* functions). The subprocess loads the thesis configuration, warms
up, then counts over N steps of set_driven_state, analyze_kinematics, compute_dynamics and
check_dynamics (steps cycling through 1..5 of the configuration), and of the out= forms of the
Jacobians. Python's small-object allocator (pymalloc, objects < 512 bytes) does not call malloc,
so a loop that allocates nothing in C++ counts (nearly) nothing. The count must be small and must not grow with the number of steps;
a control (compute_driven_jacobian without out=, which returns a new matrix) must count at least
one malloc per call, so that the counter is shown to work. Run with -s to see the counts.
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
THESIS = REPO / "data" / "kulkarni1985" / "config.json"

COUNTER_C = r"""
#define _GNU_SOURCE
#include <errno.h>
#include <stdatomic.h>
#include <stddef.h>

extern void* __libc_malloc(size_t);
extern void* __libc_calloc(size_t, size_t);
extern void* __libc_realloc(void*, size_t);
extern void* __libc_memalign(size_t, size_t);

static atomic_int counting;
static atomic_long calls;

static void count(void)
{
  if (atomic_load_explicit(&counting, memory_order_relaxed))
    atomic_fetch_add_explicit(&calls, 1, memory_order_relaxed);
}

void* malloc(size_t n) { count(); return __libc_malloc(n); }
void* calloc(size_t k, size_t n) { count(); return __libc_calloc(k, n); }
void* realloc(void* p, size_t n) { count(); return __libc_realloc(p, n); }
void* memalign(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
void* aligned_alloc(size_t a, size_t n) { count(); return __libc_memalign(a, n); }

int posix_memalign(void** out, size_t a, size_t n)
{
  count();
  if (a < sizeof(void*) || (a & (a - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}

void alloc_counter_start(void)
{
  atomic_store(&calls, 0);
  atomic_store(&counting, 1);
}

long alloc_counter_stop(void)
{
  atomic_store(&counting, 0);
  return atomic_load(&calls);
}
"""

CHILD = r"""
import ctypes, json, sys
import numpy as np
import mixedloop as ml

lib = ctypes.CDLL(None)  # the preloaded counter is in the global namespace
start, stop = lib.alloc_counter_start, lib.alloc_counter_stop
stop.restype = ctypes.c_long

c = ml.load_config(sys.argv[1])
m, t, motion, loads, solver = c.model, c.actuation, c.motion, c.loads, c.solver
data = ml.Data(m, t)
q = np.array(c.q_start)
qd = np.zeros(m.nv)
qdd = np.zeros(m.nv)
cycle = min(5, c.steps)
failed = [0]

def steps(n):
    for i in range(n):
        ml.set_driven_state(motion, 1 + i % cycle, q, qd, qdd)
        if not ml.analyze_kinematics(m, t, data, q, qd, qdd, solver):
            failed[0] += 1
        ml.compute_dynamics(m, t, data, loads)
        ml.check_dynamics(m, t, data, qd, loads)

def counted(f, *args):
    start()
    f(*args)
    return stop()

def jacobians(n):
    for _ in range(n):
        ml.compute_driven_jacobian(m, t, data)

def new_data(n):
    for _ in range(n):
        ml.Data(m, t)

point = c.points[0]
outs = (np.zeros((m.nv, t.nd)), np.zeros((3, t.nd)), np.zeros((6 * m.nloops, m.nv)))

def out_forms(n):
    for _ in range(n):
        ml.compute_driven_jacobian(m, t, data, outs[0])
        ml.compute_point_jacobian(m, t, data, point.link, point.position, outs[1])
        ml.compute_loop_jacobian(m, data, outs[2])
        ml.point_state(m, data, point)

def nothing():
    pass

steps(10)  # warm-up
jacobians(10)
out_forms(10)
out = {
    "empty": counted(nothing),
    "steps_2000": counted(steps, 2000),
    "steps_4000": counted(steps, 4000),
    "steps_2000_again": counted(steps, 2000),
    "jacobian_100": counted(jacobians, 100),
    "new_data_10": counted(new_data, 10),
    "out_forms_2000": counted(out_forms, 2000),
    "failed_steps": failed[0],
}
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def counter_lib(tmp_path_factory):
    """The malloc-counting shared library (fails, no skip, without a C compiler)."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        pytest.fail("no C compiler (cc) to build the malloc counter: install one or set CC", pytrace=False)
    d = tmp_path_factory.mktemp("alloc")
    src, lib = d / "counter.c", d / "libcounter.so"
    src.write_text(COUNTER_C)
    cp = subprocess.run([cc, "-shared", "-fPIC", "-O2", "-o", str(lib), str(src)],
                        capture_output=True, text=True)
    assert cp.returncode == 0, cp.stderr
    return lib


@pytest.fixture(scope="module")
def counts(counter_lib):
    """The counts of the child process (see CHILD)."""
    env = dict(os.environ, LD_PRELOAD=str(counter_lib))
    cp = subprocess.run([sys.executable, "-c", CHILD, str(THESIS)], capture_output=True, text=True,
                        env=env, timeout=600)
    assert cp.returncode == 0, cp.stderr
    result = json.loads(cp.stdout.strip().splitlines()[-1])
    print(f"\nmalloc calls counted: {result}")
    return result


def test_counter_counts_allocations(counts):
    """Control: a call that returns a new matrix is counted (at least once per call)."""
    assert counts["jacobian_100"] >= 100


def test_counter_counts_operator_new(counts):
    """Control: C++ operator new (std::vector, as in Data) goes through the counted malloc."""
    assert counts["new_data_10"] >= 10


def test_counter_is_off_outside_counted_calls(counts):
    assert counts["empty"] == 0


def test_steps_stay_in_range(counts):
    assert counts["failed_steps"] == 0


def test_per_step_calls_allocate_nothing(counts):
    assert counts["steps_2000"] < 20, counts
    assert counts["steps_2000_again"] < 20, counts


def test_out_forms_allocate_nothing(counts):
    """compute_*_jacobian(..., out) and point_state (a small result) after warm-up."""
    assert counts["out_forms_2000"] < 20, counts


def test_allocations_do_not_grow_with_steps(counts):
    assert counts["steps_4000"] <= max(counts["steps_2000"], counts["steps_2000_again"]), counts
