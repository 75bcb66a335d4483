"""Sweeps and batches from Python (mixedloop.sweep, run_many, expand_parameters).

Consistency checks: a sweep's stacked tables against each variant's configuration edited, written
and run alone through run() (the file reader's path, not the sweep's in-place edits), one thread
against two, the sweep's order against expand_parameters. The failing variants are checked against
what the C++ suite and the CLI establish (a dead point on step 3 of dead_point_step3.json).
"""
import copy
import json
import re

import numpy as np
import pytest

import mixedloop as ml


def set_path(doc, path, value):
    """Sets the number at a key path such as 'motion.driven[0].velocity' in a JSON document."""
    keys = [int(k) if k.isdigit() else k for k in re.findall(r"[^.\[\]]+", path)]
    node = doc
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value


def run_variant(doc, paths, values, tmp_path, name):
    edited = copy.deepcopy(doc)
    for p, x in zip(paths, values):
        set_path(edited, p, float(x))
    f = tmp_path / f"{name}.json"
    f.write_text(json.dumps(edited))
    return ml.run(str(f), check=False)


def assert_same_tables(result, sweep_result, v):
    for name, table in result.tables.items():
        stacked = sweep_result[name].values[v]
        assert stacked.shape == table.values.shape, name
        assert np.array_equal(stacked, table.values, equal_nan=True), f"variant {v}, {name} table"


@pytest.fixture
def thesis(repo):
    path = repo / "data" / "kulkarni1985" / "config.json"
    return path, json.loads(path.read_text())


def test_sweep_gives_each_variant_as_run_alone(thesis, tmp_path):
    path, doc = thesis
    # A driven rate and a load-free mass (the fast path), and a link length (read again).
    parameters = {"motion.driven[0].velocity": [5.0, 10.0, 20.0],
                  "links[6].mass": [8.0, 12.0],
                  "joints[6].dh.a": [1.9, 2.1]}
    s = ml.sweep(path, parameters)
    assert s.variants == 12 and all(s.ok)
    paths, values = ml.expand_parameters(parameters)
    assert np.array_equal(s.parameter_values, values)
    for v in range(s.variants):
        alone = run_variant(doc, paths, values[v], tmp_path, f"v{v}")
        assert alone.outcome.ok
        assert_same_tables(alone, s, v)
    # The variants differ: the sweep did set the values.
    effort = s["reactions"].column("effort")
    assert not np.array_equal(effort[0], effort[1])


def test_zip_pairs_values_and_threads_do_not_change_numbers(thesis):
    path, _ = thesis
    parameters = [("motion.driven[1].velocity", np.linspace(1, 9, 7)), ("gravity[1]", np.linspace(30, 34, 7))]
    one = ml.sweep(path, parameters, combination="zip", threads=1)
    two = ml.sweep(path, parameters, combination="zip", threads=2)
    assert one.variants == 7
    assert np.array_equal(one.parameter_values, ml.expand_parameters(parameters, "zip")[1])
    for name in one.tables:
        assert np.array_equal(one[name].values, two[name].values, equal_nan=True), name


def test_failing_variants_are_reported_and_the_others_complete(repo):
    path = repo / "data" / "invalid" / "dead_point_step3.json"
    s = ml.sweep(path, {"motion.driven[0].increment": [0.1, 0.25, 0.2]})
    assert [o.status for o in s.outcomes] == ["ok", "numerical", "ok"]
    dead = s.outcomes[1]
    assert dead.failed_step == 3 and dead.steps_completed == 2
    assert dead.message.startswith(f"{path}: variant 1: step 3: loop")
    q = s["joints"].column("q")
    assert not np.isnan(q[1, 1]).any() and np.isnan(q[1, 2]).all()
    assert not np.isnan(q[0]).any() and not np.isnan(q[2]).any()


def test_a_variant_the_file_checks_refuse_gets_the_files_message(thesis):
    path, _ = thesis
    s = ml.sweep(path, {"links[2].mass": [10.0, -1.0, 11.0]})
    assert [o.status for o in s.outcomes] == ["ok", "invalid input", "ok"]
    assert s.outcomes[1].message.startswith(f"variant 1: {path}: links[2]")
    assert np.isnan(s["reactions"].values[1]).all()
    summary = s.summary()
    assert list(summary.columns) == ["variant", "links[2].mass", "status", "steps", "failed_step", "message"]
    assert list(summary["status"]) == ["ok", "invalid input", "ok"]


def test_sweep_frame_has_the_variant_and_parameter_columns(thesis):
    path, _ = thesis
    s = ml.sweep(path, {"motion.driven[0].velocity": [1.0, 2.0]}, keep=["joints"])
    assert list(s.tables) == ["joints"]
    f = s.frame("joints")
    assert list(f.columns[:4]) == ["variant", "motion.driven[0].velocity", "step", "joint"]
    assert len(f) == 2 * s.steps * s["joints"].rows
    assert f[f.variant == 1]["motion.driven[0].velocity"].eq(2.0).all()


def test_a_configuration_object_sweeps_as_its_file(thesis):
    path, doc = thesis
    from_file = ml.sweep(path, {"motion.driven[0].velocity": [3.0, 4.0]})
    from_dict = ml.sweep(doc, {"motion.driven[0].velocity": [3.0, 4.0]})
    for name in from_file.tables:
        assert np.array_equal(from_file[name].values, from_dict[name].values, equal_nan=True)


def test_run_many_gives_each_run(repo):
    configs = [repo / "data" / "kulkarni1985" / "config.json", repo / "data" / "examples" / "four_bar.json",
               repo / "data" / "invalid" / "dead_point_step3.json"]
    many = ml.run_many(configs, threads=2)
    for c, r in zip(configs, many):
        alone = ml.run(c, check=False)
        assert r.outcome == alone.outcome
        for name in alone.tables:
            assert np.array_equal(r[name].values, alone[name].values, equal_nan=True)
    assert many[2].outcome.status == "numerical"


def test_bad_sweeps_are_refused_with_the_parameter_named(thesis):
    path, _ = thesis
    with pytest.raises(ml.InputError, match=r"'links\[20\].mass': the configuration has no number there"):
        ml.sweep(path, {"links[20].mass": [1.0]})
    with pytest.raises(ml.InputError, match="zip takes the same number"):
        ml.sweep(path, {"links[0].mass": [1.0, 2.0], "links[1].mass": [1.0]}, combination="zip")
    with pytest.raises(ValueError, match="expected 'grid' or 'zip'"):
        ml.sweep(path, {"links[0].mass": [1.0]}, combination="product")
    with pytest.raises(ml.InputError, match="cannot open the file"):
        ml.sweep(str(path) + ".missing", {"links[0].mass": [1.0]})


def test_a_sweep_reads_its_file_as_load_config_does(tmp_path):
    """A directory (or a FIFO, a device) is refused at once, not read."""
    with pytest.raises(ml.InputError, match=r"not a regular file \(a directory\)"):
        ml.sweep(tmp_path, {"links[0].mass": [1.0]})
