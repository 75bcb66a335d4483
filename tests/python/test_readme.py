"""The README's Python example runs as printed (extracted from the README between its markers)
and plots what it says. Consistency check: the plotted efforts are the reactions table's, the
sweep's first variant and the base configuration's run agree where their values coincide."""
import os
import re

import numpy as np
import pytest

import mixedloop as ml


def readme_example(repo):
    text = (repo / "README.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- python-example -->\s*```python\n(.*?)```", text, re.S)
    assert m, "README.md: no ```python block after <!-- python-example -->"
    return m.group(1)


def test_the_readme_example_runs_and_plots(repo, monkeypatch):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    monkeypatch.chdir(repo)
    plt.close("all")
    namespace = {}
    exec(compile(readme_example(repo), "README.md (python example)", "exec"), namespace)
    assert plt.get_fignums(), "the example drew no figure"
    axes = plt.gcf().axes
    assert len(axes) == 2
    # The left plot's lines are the driven joints' efforts of the thesis run.
    result = ml.run(os.path.join("data", "kulkarni1985", "config.json"))
    effort = result["reactions"].column("effort")
    lines = axes[0].get_lines()
    assert len(lines) == len(namespace["driven"]) == 6
    for line in lines:
        joint = line.get_label()
        assert np.array_equal(line.get_ydata(), effort[:, result["reactions"].row(joint)])
    # The right plot: the peak effort of joint 1 over the masses; the base mass (10) is among them.
    masses, peak = axes[1].get_lines()[0].get_data()
    base = int(np.flatnonzero(masses == 10.0)[0])
    assert peak[base] == np.abs(effort[:, result["reactions"].row("1")]).max()
    assert np.all(np.diff(peak) != 0)
    plt.close("all")
