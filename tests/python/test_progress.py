"""`mlrobot run` shows its progress on stderr when stderr is a terminal (a pseudo-terminal here) and
the run lasts more than a second, and prints nothing on stderr when it is not a terminal; the
summary line on stdout comes in both cases."""
import json
import os
import pty
import re
import subprocess


def _long_run(repo, tmp_path):
    """The thesis robot for 1e6 fine steps (increments 1e-5 of the thesis's: the same branch),
    writing only solver.csv every 1000th step: some seconds of solving, little writing."""
    c = json.loads((repo / "data" / "kulkarni1985" / "config.json").read_text())
    c["motion"]["steps"] = 1000000
    for d in c["motion"]["driven"]:
        d["increment"] = d["increment"] * 1e-5
    c["output"] = {"tables": ["solver"], "every": 1000}
    path = tmp_path / "long.json"
    path.write_text(json.dumps(c))
    return path


def _read_all(fd):
    data = b""
    while True:
        try:
            chunk = os.read(fd, 65536)
        except OSError:  # EIO once the child's side is closed
            break
        if not chunk:
            break
        data += chunk
    return data


def test_progress_on_a_terminal(repo, mlrobot, tmp_path):
    config = _long_run(repo, tmp_path)
    master, slave = pty.openpty()
    p = subprocess.Popen([str(mlrobot), "run", str(config), "-o", str(tmp_path / "tty")],
                         stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    err = _read_all(master)
    out, _ = p.communicate()
    os.close(master)
    assert p.returncode == 0, err
    text = err.decode()
    shown = re.findall(r"\rmlrobot: step (\d+) / 1000000 \((\d+)%\), (\d+) steps/s, (\d+) s left", text)
    assert shown, text
    done = [int(s[0]) for s in shown]
    assert done == sorted(done) and 0 < done[-1] <= 1000000
    assert all(int(s[2]) > 0 for s in shown)
    assert text.endswith("\r\x1b[K")  # the line is cleared at the end
    assert out.decode().startswith("mlrobot: 1000000 steps in ")


def test_no_progress_without_a_terminal(repo, mlrobot, tmp_path):
    config = _long_run(repo, tmp_path)
    p = subprocess.run([str(mlrobot), "run", str(config), "-o", str(tmp_path / "pipe")],
                       capture_output=True)
    assert p.returncode == 0, p.stderr
    assert p.stderr == b""
    assert p.stdout.decode().startswith("mlrobot: 1000000 steps in ")
    assert p.stdout.decode().count("\n") == 1
