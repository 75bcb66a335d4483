"""A run on a trajectory (motion.time_step, motion.trajectory) in Python: run() gives the CLI's
tables bit for bit, with the time column after step in every frame (a consistency check)."""
import json

import numpy as np
import pandas as pd

import mixedloop as ml


def test_trajectory_run_matches_cli(repo, mlrobot, tmp_path):
    import subprocess

    c = json.loads((repo / "data" / "examples" / "four_bar.json").read_text())
    c["motion"] = {"time_step": 0.05, "driven": [{"joint": "j1"}],
                   "trajectory": {"j1": [{"duration": 1.0, "polynomial": [60, 0, 30, -20]}]},
                   "estimates": c["motion"]["estimates"]}
    c["output"] = {"directory": str(tmp_path / "out")}
    path = tmp_path / "traj.json"
    path.write_text(json.dumps(c))
    subprocess.run([str(mlrobot), "run", str(path)], check=True, capture_output=True)
    result = ml.run(str(path))
    for name in ("joints", "points", "links", "reactions", "solver"):
        frame = result[name].frame()
        csv = pd.read_csv(tmp_path / "out" / f"{name}.csv", keep_default_na=False, na_values=[""])
        assert list(frame.columns) == list(csv.columns), name
        assert list(frame.columns[:2]) == ["step", "time"]
        for col in frame.columns:
            if col in result[name].label_columns:
                assert list(frame[col]) == list(csv[col].astype(str)), (name, col)
            elif col in result[name].columns and result[name].codes[result[name].columns.index(col)]:
                # A coded text column (solver note, reactions indeterminate): the same texts.
                assert list(frame[col].astype(object).fillna("")) == list(csv[col].astype(object).fillna("")), (name, col)
            else:
                a = np.asarray(frame[col], dtype=float)
                b = np.asarray(csv[col], dtype=float)
                assert np.array_equal(a, b, equal_nan=True), (name, col)
