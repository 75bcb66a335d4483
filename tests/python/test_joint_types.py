"""Universal and spherical joints through the Python package (consistency with the CLI's tables).

The RSUR example's model names its variables as joints.csv does (theta1, theta2, rx, ry, rz),
variable_index finds them, the joint descriptions give each joint's variable range, and run()
gives the reactions table's effort_2 / effort_3 columns where the joints have them. The numbers
themselves are validated in tests/core/test_multi_axis_joints (closed form, finite differences).
"""
import pathlib

import numpy as np

import mixedloop as ml

REPO = pathlib.Path(__file__).resolve().parents[2]
RSUR = REPO / "data" / "examples" / "rsur_four_bar.json"


def test_variable_names_and_indices():
    model = ml.load_config(str(RSUR)).model
    assert model.variable_names == ["j1.theta", "j2.rx", "j2.ry", "j2.rz", "j3.theta1", "j3.theta2", "j4.theta"]
    assert model.variable_index("j2.ry") == 2
    assert model.variable_index("j3", "theta2") == 5
    info = model.joint("j2")
    assert info["type"] == "spherical" and info["var_first"] == 1 and info["var_count"] == 3
    assert model.joint("j3")["type"] == "universal"


def test_run_gives_an_effort_per_variable():
    """run(): a column per variable of the joints of several variables (the numbers are the CLI's:
    test_run_matches_cli compares every table of data/ bit for bit)."""
    result = ml.run(str(RSUR))
    table = result["reactions"]
    assert table.columns[-4:] == ["effort", "effort_2", "effort_3", "indeterminate"]
    rows = list(table.labels)
    e2, e3 = table.columns.index("effort_2"), table.columns.index("effort_3")
    spherical, universal, revolute = rows.index(("j2",)), rows.index(("j3",)), rows.index(("j1",))
    values = np.asarray(table.values)
    assert np.all(np.isfinite(values[:, spherical, e3])) and np.all(np.isfinite(values[:, universal, e2]))
    assert np.all(np.isnan(values[:, universal, e3])) and np.all(np.isnan(values[:, revolute, e2]))
    # A passive spherical joint: no effort about any of its axes.
    assert np.max(np.abs(values[:, spherical, e2:e3 + 1])) < 1e-12


def test_idle_spins_of_a_stewart_platform():
    """The 6-SPS platform's six leg spins, as mlrobot check names them (tests/cli/test_assembly)."""
    config = ml.load_config(str(REPO / "data" / "examples" / "stewart_sps.json"))
    model, spins = config.model, config.actuation.idle_spins
    assert len(spins) == 6
    for i, spin in enumerate(spins, start=1):
        assert model.joint_names[spin["joint"]] == f"base{i}"
        assert model.joint_names[spin["other_joint"]] == f"top{i}"
        assert [model.link_names[l] for l in spin["links"]] == [f"cylinder{i}", f"piston{i}"]
