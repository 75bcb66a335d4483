"""Validation: mixedloop.run() against the CLI's files.

For every run configuration under data/ that `mlrobot run` accepts, the tables of
mixedloop.run(CONFIG) must be those `mlrobot run CONFIG -o DIR` writes: the same header, the
same labels and every number bit for bit (the CSV holds the shortest round-trip text, so
float(text) is exact; an empty field is NaN). result.frame(name) must be the CSV file as pandas
reads it. Failing runs (tests/data/invalid_expectations.csv) must fail as the CLI does: a
numerical failure raises NumericalError (step, message, completed steps), a bad file InputError
with the CLI's message.
"""
import csv
import pathlib
import re
import subprocess

import numpy as np
import pandas as pd
import pytest

import mixedloop as ml

REPO = pathlib.Path(__file__).resolve().parents[2]
TABLES = ("joints", "points", "links", "reactions", "solver")
PREFIX = "mlrobot: error: "


def _run_configs():
    """Every JSON run configuration under data/ except the invalid ones."""
    return sorted(p for p in (REPO / "data").rglob("*.json") if "invalid" not in p.parts)


def _expectations():
    with open(REPO / "tests" / "data" / "invalid_expectations.csv", newline="") as f:
        return list(csv.DictReader(f))


CONFIGS = _run_configs()
INVALID = [r for r in _expectations() if r["exit_code"] == "3"]
NUMERICAL = [r for r in _expectations() if r["exit_code"] == "4"]


def _id(path):
    return str(path.relative_to(REPO / "data"))


def run_cli(mlrobot, config, out_dir):
    """Runs `mlrobot run CONFIG -o OUT_DIR`: (exit code, stderr)."""
    cp = subprocess.run([str(mlrobot), "run", str(config), "-o", str(out_dir)],
                        capture_output=True, text=True, timeout=300)
    return cp.returncode, cp.stderr


def cli_message(stderr):
    """What the CLI printed after 'mlrobot: error: ' (one line)."""
    assert stderr.startswith(PREFIX) and stderr.endswith("\n"), stderr
    return stderr[len(PREFIX):-1]


def read_csv(path):
    """(header, rows) of a CSV file, every field as text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def first_mismatch(table, rows):
    """The first CSV row whose step, labels or numbers differ from the table (None if none)."""
    nl, nr = len(table.label_columns), table.rows
    for i, row in enumerate(rows):
        s, r = divmod(i, nr)
        if row[0] != str(s + 1) or tuple(row[1:1 + nl]) != table.labels[r]:
            return f"row {i}: {row[:1 + nl]} vs step {s + 1} labels {table.labels[r]}"
        for c, text in enumerate(row[1 + nl:]):
            v = float(table.values[s, r, c])
            codes = table.codes[c] if table.codes else []
            if codes:  # a column the CSV writes as text (the solver's note): the code's text
                same = not np.isnan(v) and codes[int(v)] == text
            elif text == "":
                same = np.isnan(v)
            else:
                same = (
                float(text) == v and ml.format_number(v) == text
                and np.float64(float(text)).tobytes() == np.float64(v).tobytes())
            if not same:
                return f"step {s + 1} row {table.labels[r]} {table.columns[c]}: csv {text!r}, run {v!r}"
    return None


def check_table(table, csv_path, steps):
    """The table equals the CLI's CSV file: header, labels, numbers bit for bit, presence."""
    header, rows = read_csv(csv_path)
    assert header == ["step"] + table.label_columns + table.columns
    assert len(rows) == steps * table.rows
    assert table.values.shape[0] == steps
    assert all(len(row) == len(header) for row in rows)
    mismatch = first_mismatch(table, rows)
    assert mismatch is None, f"{csv_path.name}: {mismatch}"
    if rows:
        coded = [bool(table.codes and table.codes[c]) for c in range(len(table.columns))]
        empty = np.array([[f == "" and not coded[c] for c, f in enumerate(row[1 + len(table.label_columns):])]
                          for row in rows[:table.rows]])
        assert np.array_equal(table.present, ~empty)


@pytest.fixture(scope="module", params=CONFIGS, ids=_id)
def cli_and_run(request, mlrobot, tmp_path_factory):
    """(CLI output directory, mixedloop.run result) of one configuration."""
    out = tmp_path_factory.mktemp("cli") / "out"
    code, err = run_cli(mlrobot, request.param, out)
    assert code == 0, err
    return out, ml.run(str(request.param))


def test_configs_found():
    names = {p.name for p in CONFIGS}
    assert REPO / "data" / "kulkarni1985" / "config.json" in CONFIGS
    assert {"four_bar.json", "slider_crank.json", "spatial_loop.json"} <= names


def test_tables_bit_for_bit(cli_and_run):
    out, result = cli_and_run
    assert sorted(p.stem for p in out.glob("*.csv")) == sorted(TABLES)
    assert sorted(result.tables) == sorted(TABLES)
    assert result.outcome.ok and result.outcome.steps_completed == result.steps
    for name in TABLES:
        check_table(result[name], out / f"{name}.csv", result.steps)


def test_frames_equal_pandas_csv(cli_and_run):
    out, result = cli_and_run
    for name in TABLES:
        table = result[name]
        frame = result.frame(name)
        text = pd.read_csv(out / f"{name}.csv", dtype={c: str for c in table.label_columns},
                           keep_default_na=False, na_values=[""])
        assert list(frame.columns) == list(text.columns) == read_csv(out / f"{name}.csv")[0]
        pd.testing.assert_frame_equal(frame, text, check_dtype=False, check_exact=True)


@pytest.fixture(scope="module", params=NUMERICAL, ids=lambda r: r["file"])
def failing(request, mlrobot, tmp_path_factory):
    """(config path, CLI exit code, CLI message, CLI output directory) of a numerical failure."""
    config = REPO / "data" / "invalid" / request.param["file"]
    assert config.is_file(), config
    out = tmp_path_factory.mktemp("fail") / "out"
    code, err = run_cli(mlrobot, config, out)
    return str(config), code, cli_message(err), out


def cli_failed_step(message):
    match = re.search(r"\bstep (\d+): ", message)
    assert match, message
    return int(match.group(1))


def test_numerical_failure_raises_with_cli_step(failing):
    config, code, message, out = failing
    assert code == 4
    with pytest.raises(ml.NumericalError) as info:
        ml.run(config)
    e = info.value
    assert e.step == cli_failed_step(message)
    assert e.status in (ml.SolveStatus.DEAD_POINT, ml.SolveStatus.NO_CONVERGENCE)
    assert e.result.outcome.failed_step == e.step
    assert e.result.outcome.steps_completed == e.step - 1


def test_numerical_failure_message_is_the_cli_message(failing):
    config, _, message, _ = failing
    with pytest.raises(ml.NumericalError) as info:
        ml.run(config)
    assert str(info.value) == message


def test_numerical_failure_result_holds_completed_steps(failing):
    config, _, _, out = failing
    with pytest.raises(ml.NumericalError) as info:
        ml.run(config)
    result = info.value.result
    for name in TABLES:
        check_table(result[name], out / f"{name}.csv", result.outcome.steps_completed)


def test_check_false_returns_the_outcome(failing):
    config, _, message, out = failing
    result = ml.run(config, check=False)
    assert result.outcome.status == "numerical" and not result.outcome.ok
    assert result.outcome.failed_step == cli_failed_step(message)
    steps = result.outcome.steps_completed
    assert steps == result.outcome.failed_step - 1
    for name in TABLES:
        check_table(result[name], out / f"{name}.csv", steps)


@pytest.mark.parametrize("row", INVALID, ids=lambda r: r["file"])
def test_input_error_message_is_the_cli_message(row, mlrobot, tmp_path):
    config = str(REPO / "data" / "invalid" / row["file"])
    code, err = run_cli(mlrobot, config, tmp_path / "out")
    assert str(code) == row["exit_code"]
    with pytest.raises(ml.InputError) as info:
        ml.run(config)
    assert str(info.value) == cli_message(err)
    for fragment in row["message_fragments"].split("|"):
        assert fragment in str(info.value)
