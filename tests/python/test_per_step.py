"""Per-step API: consistency checks against run(), and validation of the Jacobians.

Consistency check: a Python loop of set_driven_state, analyze_kinematics, compute_dynamics and
check_dynamics on the thesis robot (task built with make_actuation) gives run()'s joints,
reactions and solver numbers bit for bit (and the joints its `indeterminate` column marks are
those compute_reaction_freedoms gives freedoms); q, qd, qdd are float64 arrays updated in place, other
arrays are refused with a TypeError (not copied); Data's arrays are read-only views that keep the
Data alive; the model's names are the CLI's CSV labels.

Validation: the Jacobians against central finite differences of the loop closure (S, the point
Jacobian), J_loop qd = 0 for the solved rates.
"""
import csv
import gc
import json
import math
import pathlib
import subprocess

import numpy as np
import pytest

import mixedloop as ml

REPO = pathlib.Path(__file__).resolve().parents[2]
THESIS = REPO / "data" / "kulkarni1985" / "config.json"
JACOBIAN_CONFIGS = [THESIS, REPO / "data" / "urdf" / "spatial_loop.json",
                    REPO / "data" / "examples" / "slider_crank.json"]
H = 1e-5  # finite-difference step (radians, lengths)


def bits(a):
    """The bytes of a float64 array (bit-for-bit comparison, NaN payloads aside)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    return np.where(np.isnan(a), np.nan, a).tobytes()


def driven_joints(config):
    """The driven joints' names, in the order of config.actuation."""
    names = []
    for v in config.actuation.driven_variables:
        joint = config.model.variables[v][0]
        if joint not in names:
            names.append(joint)
    return names


def new_state(config):
    """Fresh q (the estimates), qd, qdd as run() starts them."""
    nv = config.model.nv
    return np.array(config.q_start, dtype=np.float64), np.zeros(nv), np.zeros(nv)


def closed_at(config, step, task=None):
    """(task, data, q, qd, qdd) after the steps 1..step of the Python loop."""
    task = task or config.actuation
    data = ml.Data(config.model, task)
    q, qd, qdd = new_state(config)
    for s in range(1, step + 1):
        ml.set_driven_state(config.motion, s, q, qd, qdd)
        assert ml.analyze_kinematics(config.model, task, data, q, qd, qdd, config.solver)
    return task, data, q, qd, qdd


@pytest.fixture(scope="module")
def thesis():
    return ml.load_config(str(THESIS))


@pytest.fixture(scope="module")
def thesis_run():
    return ml.run(str(THESIS))


# ---- the step loop against run() ---------------------------------------------------------------

def table_q(config, q, step):
    """q in the joints table's units (angles in config.angle_unit), as the C++ converts it; a
    driven angle as the file gives it: position + (step - 1) * increment, from the JSON."""
    factor = 1.0 / (math.pi / 180.0) if config.angle_unit == "deg" else 1.0
    theta = np.array([kind == "theta" for _, kind in config.model.variables])
    out = np.where(theta, q * factor, q)
    given = json.loads(pathlib.Path(config.path).read_text())["motion"]["driven"]
    names = [name for name, _ in config.model.variables]
    for d in given:
        v = names.index(d["joint"])  # revolute joints here: one variable each
        if theta[v]:
            out[v] = d["position"] + (step - 1) * d.get("increment", 0.0)
    return out


def effort_column(model, effort):
    """The reactions table's 'effort' column from Data.effort: the joint's first variable."""
    out = []
    for j in range(model.njoints):
        info = model.joint(j)
        v = info["var_theta"] if info["var_theta"] >= 0 else info["var_s"]
        out.append(effort[v] if v >= 0 else np.nan)
    return np.array(out)


def test_make_actuation_matches_config_task(thesis):
    task = ml.make_actuation(thesis.model, driven_joints(thesis))
    assert task.driven_variables == thesis.actuation.driven_variables
    assert task.unknown_variables == thesis.actuation.unknown_variables
    assert task.group_loops == thesis.actuation.group_loops


def test_python_loop_matches_run_bit_for_bit(thesis, thesis_run):
    m = thesis.model
    task = ml.make_actuation(m, driven_joints(thesis))
    data = ml.Data(m, task)
    q, qd, qdd = new_state(thesis)
    joints, reactions, solver = thesis_run["joints"], thesis_run["reactions"], thesis_run["solver"]
    assert thesis_run.steps == thesis.steps
    for step in range(1, thesis.steps + 1):
        ml.set_driven_state(thesis.motion, step, q, qd, qdd)
        assert ml.analyze_kinematics(m, task, data, q, qd, qdd, thesis.solver)
        ml.compute_dynamics(m, task, data, thesis.loads)
        report = ml.check_dynamics(m, task, data, qd, thesis.loads)
        k = step - 1
        assert bits(table_q(thesis, q, step)) == bits(joints.column("q")[k]), f"q, step {step}"
        assert bits(qd) == bits(joints.column("qd")[k]), f"qd, step {step}"
        assert bits(qdd) == bits(joints.column("qdd")[k]), f"qdd, step {step}"
        assert bits(effort_column(m, data.effort)) == bits(reactions.column("effort")[k]), f"effort, step {step}"
        assert bits(data.reactions) == bits(reactions.values[k, :, 0:6]), f"reactions, step {step}"
        # The joints the table marks as having convention components are those with freedoms.
        ml.compute_reaction_freedoms(m, task, data)
        free = [f.size > 0 and np.abs(f).max() > 0 for f in data.reaction_freedoms]
        assert free == [c != 0 for c in reactions.column("indeterminate")[k]], f"indeterminate, step {step}"
        assert [r[0] for r in data.loop_reports] == list(solver.column("iterations")[k])
        assert bits([report.wrench_imbalance] * m.nloops) == bits(solver.column("wrench_imbalance")[k])
        assert bits([report.power_residual] * m.nloops) == bits(solver.column("power_residual")[k])


# ---- q, qd, qdd: float64, contiguous, writable, in place ---------------------------------------

def test_analyze_kinematics_writes_q_in_place(thesis):
    m, task = thesis.model, thesis.actuation
    data = ml.Data(m, task)
    q, qd, qdd = new_state(thesis)
    ids = (id(q), id(qd), id(qdd))
    ml.set_driven_state(thesis.motion, 1, q, qd, qdd)
    before = q.copy()
    assert ml.analyze_kinematics(m, task, data, q, qd, qdd, thesis.solver)
    assert (id(q), id(qd), id(qdd)) == ids
    unknown = task.unknown_variables
    assert not np.array_equal(q[unknown], before[unknown])
    assert np.array_equal(q[task.driven_variables], before[task.driven_variables])
    assert np.any(qd[unknown] != 0)


def bad_arrays(nv):
    """Arrays of size nv that must be refused: (name, the array, its base or itself)."""
    f32 = np.zeros(nv, dtype=np.float32)
    strided_base = np.zeros(2 * nv)
    readonly = np.zeros(nv)
    readonly.flags.writeable = False
    ints = np.zeros(nv, dtype=np.int64)
    return [("float32", f32, f32), ("non-contiguous", strided_base[::2], strided_base),
            ("read-only", readonly, readonly), ("int64", ints, ints)]


@pytest.mark.parametrize("which", ["float32", "non-contiguous", "read-only", "int64"])
@pytest.mark.parametrize("arg", [0, 1, 2])
def test_refused_arrays_raise_and_are_not_written(thesis, which, arg):
    m, task = thesis.model, thesis.actuation
    _, bad, base = next(b for b in bad_arrays(m.nv) if b[0] == which)
    arrays = list(new_state(thesis))
    arrays[arg] = bad
    with pytest.raises(TypeError):
        ml.set_driven_state(thesis.motion, 1, *arrays)
    with pytest.raises(TypeError):
        ml.analyze_kinematics(m, task, ml.Data(m, task), *arrays, thesis.solver)
    assert not np.any(base), "a refused array was written"


def test_list_is_refused(thesis):
    q, qd, qdd = new_state(thesis)
    with pytest.raises(TypeError):
        ml.set_driven_state(thesis.motion, 1, list(q), qd, qdd)


# ---- Data's arrays: read-only views that keep the Data alive -----------------------------------

VIEWS = ("effort", "reactions", "link_placements")


@pytest.mark.parametrize("name", VIEWS)
def test_data_view_is_read_only(thesis, name):
    task, data, *_ = closed_at(thesis, 1)
    ml.compute_dynamics(thesis.model, task, data, thesis.loads)
    view = getattr(data, name)
    assert view.dtype == np.float64 and not view.flags.writeable
    with pytest.raises(ValueError):
        view[(0,) * view.ndim] = 1.0


@pytest.mark.parametrize("name", VIEWS)
def test_data_view_is_not_a_copy(thesis, name):
    m = thesis.model
    task, data, q, qd, qdd = closed_at(thesis, 1)
    ml.compute_dynamics(m, task, data, thesis.loads)
    view = getattr(data, name)
    first = view.copy()
    assert np.shares_memory(view, getattr(data, name))
    ml.set_driven_state(thesis.motion, 2, q, qd, qdd)
    assert ml.analyze_kinematics(m, task, data, q, qd, qdd, thesis.solver)
    ml.compute_dynamics(m, task, data, thesis.loads)
    assert not np.array_equal(view, first), "the view did not follow the Data"
    assert np.array_equal(view, getattr(data, name))


@pytest.mark.parametrize("name", VIEWS)
def test_data_view_keeps_data_alive(thesis, name):
    m = thesis.model
    task, data, *_ = closed_at(thesis, 1)
    ml.compute_dynamics(m, task, data, thesis.loads)
    view = getattr(data, name)
    expected = view.copy()
    del data
    gc.collect()
    # Reuse the freed memory if it was freed: other Data at other steps.
    others = [closed_at(thesis, 3, task) for _ in range(4)]
    for t, d, *_ in others:
        ml.compute_dynamics(m, t, d, thesis.loads)
    assert np.array_equal(view, expected)


# ---- Jacobians (validation against finite differences) -----------------------------------------

def closed_perturbed(config, q, variable, delta):
    """(q, data) of the loops closed with q[variable] moved by delta (a new Data)."""
    q = q.copy()
    q[variable] += delta
    data = ml.Data(config.model, config.actuation)
    assert ml.solve_loop_closure(config.model, config.actuation, data, q, config.solver)
    return q, data


def central_differences(config, q, of):
    """Columns d of(q, data) / d q_driven[i] by central differences, of() returning a vector."""
    cols = []
    for v in config.actuation.driven_variables:
        plus, minus = closed_perturbed(config, q, v, H), closed_perturbed(config, q, v, -H)
        cols.append((of(*plus) - of(*minus)) / (2 * H))
    return np.column_stack(cols)


def assert_close_to_fd(J, fd):
    scale = max(1.0, np.abs(fd).max())
    assert J.shape == fd.shape
    assert np.abs(J - fd).max() <= 1e-7 * scale, np.abs(J - fd).max()


@pytest.fixture(scope="module", params=JACOBIAN_CONFIGS, ids=lambda p: p.stem)
def closed(request):
    """(config, data, q, qd) closed on step 3 of the configuration."""
    config = ml.load_config(str(request.param))
    _, data, q, qd, _ = closed_at(config, 3)
    return config, data, q, qd


def test_driven_jacobian_matches_finite_differences(closed):
    config, data, q, _ = closed
    S = ml.compute_driven_jacobian(config.model, config.actuation, data)
    assert S.shape == (config.model.nv, config.actuation.nd)
    assert_close_to_fd(S, central_differences(config, q, lambda qq, _: qq))


def test_point_jacobian_matches_finite_differences(closed):
    config, data, q, _ = closed
    m, task = config.model, config.actuation
    assert len(config.points) > 0
    for p in config.points:
        J = ml.compute_point_jacobian(m, task, data, p.link, p.position)
        fd = central_differences(config, q, lambda _, d: ml.point_state(m, d, p).position)
        assert_close_to_fd(J, fd)


def test_loop_jacobian_annihilates_solved_rates(closed):
    config, data, q, qd = closed
    m, task = config.model, config.actuation
    L = ml.compute_loop_jacobian(m, data)
    assert L.shape == (6 * m.nloops, m.nv)
    assert np.linalg.norm(qd) > 0 and np.linalg.norm(L) > 0
    assert np.linalg.norm(L @ qd) <= 1e-12 * np.linalg.norm(L) * np.linalg.norm(qd)
    S = ml.compute_driven_jacobian(m, task, data)
    assert np.abs(L @ S).max() <= 1e-12 * np.linalg.norm(L) * np.linalg.norm(S)


def test_driven_jacobian_gives_solved_rates(closed):
    config, data, _, qd = closed
    S = ml.compute_driven_jacobian(config.model, config.actuation, data)
    np.testing.assert_allclose(S @ qd[config.actuation.driven_variables], qd, rtol=0,
                               atol=1e-12 * max(1.0, np.abs(qd).max()))


def jacobian_calls(config, data):
    """name -> (call without out, call with out) of each Jacobian with an out= form."""
    m, t = config.model, config.actuation
    p = config.points[0]
    base = ml.ReferenceFrame.BASE
    return {
        "loop": (lambda: ml.compute_loop_jacobian(m, data), lambda o: ml.compute_loop_jacobian(m, data, o)),
        "driven": (lambda: ml.compute_driven_jacobian(m, t, data),
                   lambda o: ml.compute_driven_jacobian(m, t, data, o)),
        "point": (lambda: ml.compute_point_jacobian(m, t, data, p.link, p.position),
                  lambda o: ml.compute_point_jacobian(m, t, data, p.link, p.position, o)),
        "frame": (lambda: ml.compute_frame_jacobian(m, t, data, p.link, base),
                  lambda o: ml.compute_frame_jacobian(m, t, data, p.link, base, o)),
    }


@pytest.mark.parametrize("kind", ["loop", "driven", "point", "frame"])
@pytest.mark.parametrize("layout", ["C", "F", "strided"])
def test_out_form_writes_into_out_and_returns_it(closed, kind, layout):
    config, data, *_ = closed
    new, into = jacobian_calls(config, data)[kind]
    expected = new()
    if layout == "strided":
        out = np.full((2 * expected.shape[0], 3 * expected.shape[1]), np.nan)[::2, ::3]
    else:
        out = np.full(expected.shape, np.nan, order=layout)
    assert into(out) is out
    assert np.array_equal(out, expected)


@pytest.mark.parametrize("kind", ["loop", "driven", "point", "frame"])
def test_out_of_wrong_shape_raises_value_error(closed, kind):
    config, data, *_ = closed
    new, into = jacobian_calls(config, data)[kind]
    rows, cols = new().shape
    for shape in [(rows, cols + 1), (rows + 1, cols), (cols, rows) if rows != cols else (rows, 2 * cols)]:
        out = np.full(shape, np.nan)
        with pytest.raises(ValueError, match="expected"):
            into(out)
        assert np.all(np.isnan(out)), "a refused out was written"


@pytest.mark.parametrize("kind", ["loop", "driven", "point", "frame"])
def test_out_that_would_need_a_conversion_is_refused(closed, kind):
    """A float32, int64, read-only or 1-D out is a TypeError: a converted copy would take the
    result and leave out as it was."""
    config, data, *_ = closed
    new, into = jacobian_calls(config, data)[kind]
    shape = new().shape
    read_only = np.zeros(shape)
    read_only.flags.writeable = False
    for out in [np.zeros(shape, dtype=np.float32), np.zeros(shape, dtype=np.int64), read_only,
                np.zeros(shape[0] * shape[1])]:
        with pytest.raises(TypeError, match="out: expected a writable 2-D float64"):
            into(out)
        assert not np.any(out), "a refused out was written"


# ---- names -------------------------------------------------------------------------------------

def test_make_actuation_unknown_joint_raises_model_error(thesis):
    with pytest.raises(ml.ModelError, match="no_such_joint") as info:
        ml.make_actuation(thesis.model, driven_joints(thesis)[:-1] + ["no_such_joint"])
    assert isinstance(info.value, ValueError)


@pytest.fixture(scope="module")
def cli_labels(mlrobot, tmp_path_factory):
    """table name -> the label fields of each row of step 1, from the CLI's CSV files."""
    out = tmp_path_factory.mktemp("labels")
    cp = subprocess.run([str(mlrobot), "run", str(THESIS), "-o", str(out)], capture_output=True, text=True)
    assert cp.returncode == 0, cp.stderr
    labels = {}
    for name in ("joints", "points", "links", "reactions", "solver"):
        with open(out / f"{name}.csv", newline="") as f:
            rows = list(csv.reader(f))
        nl = {"joints": 2, "points": 2}.get(name, 1)
        labels[name] = [tuple(r[1:1 + nl]) for r in rows[1:] if r[0] == "1"]
    return labels


def test_model_names_are_the_csv_labels(thesis, cli_labels):
    m = thesis.model
    assert cli_labels["joints"] == [tuple(n.split(".")) for n in m.variable_names] == list(m.variables)
    assert cli_labels["links"] == [(n,) for n in m.link_names[1:]]
    assert cli_labels["reactions"] == [(n,) for n in m.joint_names]
    assert cli_labels["solver"] == [(n,) for n in m.loop_names]
    assert cli_labels["points"] == [(p.name, m.link_names[p.link]) for p in thesis.points]


def test_variable_index_is_the_joints_row(thesis, cli_labels):
    m = thesis.model
    assert m.variable_index("2.theta") == cli_labels["joints"].index(("2", "theta"))
    for row, (joint, kind) in enumerate(cli_labels["joints"]):
        assert m.variable_index(f"{joint}.{kind}") == row == m.variable_index(joint, kind)
    for j, name in enumerate(m.joint_names):
        assert m.joint_index(name) == j
    for l, name in enumerate(m.link_names):
        assert m.link_index(name) == l
