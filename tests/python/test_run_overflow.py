"""Validation against the CLI: a run whose inputs overflow double precision stops as `mlrobot
run` stops it, with NumericalError naming the step and the quantity that is not finite."""
import json
import subprocess

import numpy as np
import pytest

import mixedloop as ml


def test_an_overflowing_rate_raises_with_the_quantity(repo, mlrobot, tmp_path):
    doc = json.loads((repo / "data" / "kulkarni1985" / "config.json").read_text())
    doc["motion"]["driven"][0]["velocity"] = 1e200
    doc["output"]["directory"] = str(tmp_path / "out")
    path = tmp_path / "overflow.json"
    path.write_text(json.dumps(doc))
    cli = subprocess.run([str(mlrobot), "run", str(path)], capture_output=True, text=True)
    assert cli.returncode == 4
    with pytest.raises(ml.NumericalError) as info:
        ml.run(path)
    e = info.value
    assert cli.stderr.strip() == f"mlrobot: error: {e}"
    assert e.step == 1 and e.quantity and e.quantity in str(e)
    assert e.status == ml.SolveStatus.OK  # the loops closed; a result is not finite
    assert e.result.outcome.steps_completed == 0
    assert all(t.values.shape[0] == 0 for t in e.result.tables.values())
    assert not any(np.isinf(t.values).any() for t in e.result.tables.values())
