"""The HTML report (`mlrobot report`, `mlrobot run --report`) in headless Chromium.

The page is opened from file:// in Debian's chromium (/usr/bin/chromium, or $CHROMIUM), driven by
playwright without any browser download, with WebGL in software (SwiftShader):

- the plots hold the CSV tables' numbers, bit for bit: every series of every plot, for every
  choice of its list, as uPlot holds it, equals the field of `mlrobot run`'s CSV file (a
  consistency check: both come from the library's TableValues);
- the summary's extrema equal those computed here from the CSV files (consistency check);
- the 3D view is drawn (the canvas is not blank) and differs between two steps given in the URL
  fragment (#step=N);
- a run of 1e4 steps of the thesis robot is thinned as stated, opens and animates;
- a run that stops on a dead point gets a report of its complete steps, saying why; a report that
  cannot be written exits 5 naming the file and the system's reason.

REPORT_SCREENSHOT_DIR=DIR keeps the screenshots (docs/report-thesis.png is one).
"""
import csv
import io
import json
import math
import os
import pathlib
import re
import resource
import shutil
import signal
import struct
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
TABLES = ("joints", "points", "links", "reactions", "solver")
CHROMIUM_ARGS = [
    "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


def chromium_path():
    path = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not os.access(path, os.X_OK):
        pytest.fail(f"chromium not found at {path}: install Debian's chromium "
                    "(scripts/install-deps.sh) or set CHROMIUM", pytrace=False)
    return path


@pytest.fixture(scope="module")
def playwright():
    """Playwright, for launching /usr/bin/chromium (no browser of its own is downloaded)."""
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="module")
def browser(playwright):
    """Headless chromium through playwright (fails, no skip, if either is missing)."""
    b = playwright.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS,
                                   chromium_sandbox=False)
    yield b
    b.close()


def open_page(browser, html, fragment=""):
    """The report at file://HTML#FRAGMENT, once its first frame is drawn; page errors fail."""
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(pathlib.Path(html).as_uri() + ("#" + fragment if fragment else ""))
    page.wait_for_function("['ready', 'error'].includes(document.body.dataset.state)", timeout=120000)
    state = page.evaluate("document.body.dataset.state")
    assert state == "ready" and not errors, (state, errors, page.inner_text("#error"))
    return page


def read_table(path):
    """(header, rows) of a CSV file, every field as text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def page_data(html):
    """The JSON data of a report file, read from the file itself."""
    text = pathlib.Path(html).read_text()
    m = re.search(r'<script type="application/json" id="mlrobot-data">(.*?)</script>', text, re.S)
    assert m, "no mlrobot-data element"
    return json.loads(m.group(1))


def run(mlrobot, *args, **kw):
    return subprocess.run([str(mlrobot), *map(str, args)], capture_output=True, text=True,
                          timeout=600, **kw)


def number(text):
    return None if text == "" else float(text)


def bits(x):
    """A plotted or CSV value as its bits (None for an empty field / a gap); the page's dump
    writes -0 as "-0"."""
    if x is None:
        return None
    return struct.pack("<d", -0.0 if x == "-0" else float(x))


CONFIGS = ["kulkarni1985/config.json", "urdf/spatial_loop.json", "urdf/fourbar.json",
           "urdf/kulkarni1985.json", "examples/slider_crank.json", "examples/four_bar.json",
           "examples/palletizing_arm.json"]


@pytest.mark.parametrize("config", CONFIGS)
def test_plots_hold_the_tables(mlrobot, browser, tmp_path, config):
    """Every plotted number is the CSV field of its table, row, column and step, bit for bit."""
    out = tmp_path / "out"
    cp = run(mlrobot, "run", REPO / "data" / config, "-o", out, "--report")
    assert cp.returncode == 0, cp.stderr
    html = out / "report.html"
    page = open_page(browser, html)
    plotted = json.loads(page.evaluate("window.mlrobotReport.dumpPlots()"))
    page.close()
    data = page_data(html)
    tables = {t: read_table(out / f"{t}.csv") for t in TABLES}
    compare = data["meta"].get("compare")
    if data["meta"]["model"]["loops"]:
        # The comparison with the open-loop robot: its plots against mlrobot compare's table.
        assert compare is not None
        cp = run(mlrobot, "compare", REPO / "data" / config, "-o", out)
        assert cp.returncode == 0, cp.stderr
        tables["compare"] = read_table(out / "compare.csv")
    else:
        assert compare is None
    steps = sorted({int(r[0]) for r in tables["joints"][1]})
    assert plotted["x_label"] == "step"
    covered = set()
    compared = 0
    negative_zeros = 0
    for p in plotted["plots"]:
        assert p["x"] == steps  # every step is a frame in these short runs
        if p["table"] == "compare":
            header, rows = tables["compare"]
            na = len(compare["actuators"])
            a = p["row"]
            assert p["label"] == [compare["actuators"][a]["name"], compare["actuators"][a]["correspondence"]]
            for name, ys in zip(p["names"], p["ys"]):
                c = header.index({"mixed-loop robot": "effort_mixed", "open-loop robot": "effort_open"}[name])
                for i, s in enumerate(steps):
                    row = rows[(s - 1) * na + a]
                    assert row[0] == str(s) and row[3] == compare["actuators"][a]["correspondence"]
                    assert bits(ys[i]) == bits(number(row[c])), ("compare", a, name, s)
                    compared += 1
                covered.add(("compare", a, name))
            continue
        header, rows = tables[p["table"]]
        layout = data["meta"]["tables"][p["table"]]
        nrows = len(layout["labels"])
        nlabels = len(layout["label_columns"])
        if p["row"] is None:  # the efforts of the driven joints: one series per joint
            names = [r[0] for r in layout["labels"]]
            for name, ys in zip(p["names"], p["ys"]):
                joint = name.split(" (")[0]
                column = "effort_s" if name.endswith("(force)") else "effort"
                c, r = header.index(column), names.index(joint)
                for i, s in enumerate(steps):
                    assert bits(ys[i]) == bits(number(rows[(s - 1) * nrows + r][c]))
                    compared += 1
            continue
        r = p["row"]
        assert p["label"] == layout["labels"][r]
        for name, ys in zip(p["names"], p["ys"]):
            assert len(ys) == len(steps)
            if name == "dead-point tolerance":
                assert ys == [data["meta"]["dead_point_tolerance"]] * len(steps)
                continue
            c = header.index(name)
            for i, s in enumerate(steps):
                row = rows[(s - 1) * nrows + r]
                assert row[0] == str(s) and row[1:1 + nlabels] == layout["labels"][r]
                assert bits(ys[i]) == bits(number(row[c])), (p["table"], r, name, s)
                negative_zeros += row[c] == "-0"
                compared += 1
            covered.add((p["table"], r, name))
    # Every row and column of every table is plotted, but for columns empty in the CSV.
    for t in TABLES:
        header, rows = tables[t]
        layout = data["meta"]["tables"][t]
        nrows = len(layout["labels"])
        for r in range(nrows):
            for name in layout["number_columns"]:
                c = header.index(name)
                if all(rows[k * nrows + r][c] == "" for k in range(len(steps))):
                    continue
                if name in layout["codes"]:  # a text column (the solver's note) is not plotted
                    continue
                assert (t, r, name) in covered, (t, r, name)
    if compare:  # every actuator, in each robot that has it
        for a, act in enumerate(compare["actuators"]):
            for robot, present in (("mixed-loop robot", act["mixed"]), ("open-loop robot", act["open"])):
                assert (("compare", a, robot) in covered) == present, (a, robot)
    assert compared > 100
    print(f"{config}: {compared} plotted numbers equal to the CSV fields bit for bit "
          f"({negative_zeros} of them -0)")


@pytest.mark.parametrize("config", CONFIGS[:2])
def test_summary_matches_the_tables(mlrobot, tmp_path, config):
    """The summary's extrema and their steps, computed here from the CSV files."""
    out = tmp_path / "out"
    cp = run(mlrobot, "run", REPO / "data" / config, "-o", out, "--report")
    assert cp.returncode == 0, cp.stderr
    s = page_data(out / "report.html")["meta"]["summary"]
    joints = json.loads((REPO / "data" / config).read_text())["motion"]["driven"]
    header, rows = read_table(out / "reactions.csv")
    c = header.index("effort")
    driven = [d["joint"] for d in joints]
    assert sorted(e["name"] for e in s["peak_effort"]) == sorted(driven)
    for e in s["peak_effort"]:
        mine = [(abs(float(r[c])), int(r[0])) for r in rows if r[1] == e["name"]]
        best = max(v for v, _ in mine)
        assert e["value"] == best and e["step"] == min(st for v, st in mine if v == best)
    header, rows = read_table(out / "solver.csv")
    sig, res = header.index("sigma_min"), header.index("residual")
    smallest = min(float(r[sig]) for r in rows)
    assert s["min_sigma"]["value"] == smallest
    assert s["min_sigma"]["step"] == min(int(r[0]) for r in rows if float(r[sig]) == smallest)
    assert s["max_residual"]["value"] == max(float(r[res]) for r in rows)
    for key, col in (("max_wrench_imbalance", "wrench_imbalance"), ("max_power_residual", "power_residual")):
        k = header.index(col)
        assert s[key]["value"] == max(abs(float(r[k])) for r in rows)


def view_pixels(page):
    """The 3D view's pixels (RGB), from a screenshot of its element."""
    from PIL import Image
    png = page.locator("#view canvas").screenshot()
    return Image.open(io.BytesIO(png)).convert("RGB"), png


@pytest.mark.parametrize("config,steps", [("kulkarni1985/config.json", (1, 5)),
                                          ("urdf/spatial_loop.json", (1, 10))])
def test_view_is_drawn_and_moves(mlrobot, browser, tmp_path, config, steps):
    """The canvas holds a drawing (many colours, not one), and two steps give two pictures."""
    from PIL import ImageChops, ImageStat
    out = tmp_path / "out"
    cp = run(mlrobot, "report", pathlib.Path("data") / config, "-o", out, cwd=REPO)
    assert cp.returncode == 0, cp.stderr
    images = []
    for step in steps:
        page = open_page(browser, out / "report.html", f"step={step}")
        assert page.evaluate("document.body.dataset.step") == str(step)
        img, png = view_pixels(page)
        page.close()
        stat = ImageStat.Stat(img.convert("L"))
        colours = len(img.getcolors(maxcolors=1 << 20) or [])
        # Not blank: the white background plus shaded links, joints, axes and traces.
        assert stat.var[0] > 50 and colours > 50, (step, stat.var, colours)
        non_white = sum(img.convert("L").histogram()[:200]) / (img.width * img.height)
        assert non_white > 0.005, non_white
        images.append(img)
        keep = os.environ.get("REPORT_SCREENSHOT_DIR")
        if keep:
            name = config.replace("/", "_").replace(".json", "")
            pathlib.Path(keep).mkdir(parents=True, exist_ok=True)
            (pathlib.Path(keep) / f"{name}_step{step}.png").write_bytes(png)
            page = open_page(browser, out / "report.html", f"step={step}")
            page.screenshot(path=str(pathlib.Path(keep) / f"{name}_page_step{step}.png"))
            page.close()
    # A fragment changed in the open page moves it too.
    page = open_page(browser, out / "report.html", f"step={steps[0]}")
    page.evaluate(f"location.hash = 'step={steps[1]}'")
    page.wait_for_function(f"document.body.dataset.step === '{steps[1]}'", timeout=30000)
    page.close()
    diff = ImageChops.difference(images[0], images[1]).convert("L")
    changed = sum(diff.histogram()[31:]) / (diff.width * diff.height)
    assert changed > 0.002, changed


def thesis_long(tmp_path, steps, scale=1e-3):
    """The thesis robot with `steps` steps and increments `scale` times the thesis's (1e4 steps
    at 1e-3 cover ten of the thesis's steps and stay on its branch)."""
    c = json.loads((REPO / "data" / "kulkarni1985" / "config.json").read_text())
    c["motion"]["steps"] = steps
    for d in c["motion"]["driven"]:
        d["increment"] *= scale
    path = tmp_path / "long.json"
    path.write_text(json.dumps(c))
    return path


def test_long_run_is_thinned_and_animates(mlrobot, browser, tmp_path):
    """1e4 steps: at most 1000 regular frames (every 10th step) plus the first, the last and the
    extrema's steps; the page opens and its frames advance while playing."""
    out = tmp_path / "out"
    cp = run(mlrobot, "report", thesis_long(tmp_path, 10000), "-o", out)
    assert cp.returncode == 0, cp.stderr
    html = out / "report.html"
    data = page_data(html)
    frames = data["steps"]
    assert frames[0] == 1 and frames[-1] == 10000
    assert data["meta"]["thinning"]["every"] == 10
    regular = [s for s in frames if (s - 1) % 10 == 0]
    assert regular == list(range(1, 10001, 10))
    s = data["meta"]["summary"]
    extrema = {e["step"] for e in s["peak_effort"]} | {s[k]["step"] for k in (
        "min_sigma", "max_residual", "max_wrench_imbalance", "max_power_residual")}
    assert extrema <= set(frames)
    assert set(frames) - set(regular) <= extrema | {10000}
    assert len(data["geometry"]) == len(frames) == len(data["tables"]["joints"])
    size = html.stat().st_size
    print(f"report of 1e4 thesis steps: {size} bytes, {len(frames)} frames")
    assert size < 8e6
    page = open_page(browser, html, "play")
    page.wait_for_function("window.mlrobotReport.frame() >= 20", timeout=120000)
    drawn = int(page.evaluate("document.body.dataset.framesDrawn"))
    page.wait_for_function(f"Number(document.body.dataset.framesDrawn) > {drawn}", timeout=60000)
    page.evaluate("window.mlrobotReport.pause()")
    frame = page.evaluate("window.mlrobotReport.frame()")
    assert page.evaluate("document.body.dataset.step") == str(frames[frame])
    page.close()


def test_stopped_run_gets_a_report(mlrobot, browser, tmp_path):
    """A dead point at step 3: exit 4, the report of steps 1-2 says where and why it stopped."""
    config = REPO / "data" / "invalid" / "dead_point_step3.json"
    for args in (["report", config, "-o", tmp_path / "a"], ["run", config, "-o", tmp_path / "b", "--report"]):
        cp = run(mlrobot, *args)
        assert cp.returncode == 4, cp.stderr
        assert cp.stderr.count("step 3:") == 1 and "dead point" in cp.stderr, cp.stderr
    for d in ("a", "b"):
        data = page_data(tmp_path / d / "report.html")
        assert data["steps"] == [1, 2]
        st = data["meta"]["status"]
        assert not st["complete"] and st["stopped_at_step"] == 3 and st["steps_complete"] == 2
        assert "dead point" in st["why"]
    header, rows = read_table(tmp_path / "b" / "joints.csv")
    data = page_data(tmp_path / "b" / "report.html")
    values = [number(x) for r in rows for x in r[3:]]
    assert [x for step in data["tables"]["joints"] for x in step] == values
    page = open_page(browser, tmp_path / "a" / "report.html")
    status = page.inner_text("#status")
    page.close()
    assert status.startswith("Stopped at step 3: 2 of ") and "dead point" in status, status


def test_report_without_a_complete_step(mlrobot, browser, tmp_path):
    """A loop that cannot close on step 1: exit 4, and a page that says so, with nothing drawn."""
    out = tmp_path / "out"
    cp = run(mlrobot, "report", REPO / "data" / "invalid" / "loop_cannot_close.json", "-o", out)
    assert cp.returncode == 4, cp.stderr
    assert page_data(out / "report.html")["steps"] == []
    page = open_page(browser, out / "report.html")
    status = page.inner_text("#status")
    page.close()
    assert status.startswith("Stopped at step 1: 0 of ") and "no convergence" in status, status


def test_report_that_cannot_be_written(mlrobot, tmp_path):
    """Exit 5 with the file and the system's reason; a symlink at the name is replaced, its
    target untouched; no temporary is left."""
    config = REPO / "data" / "urdf" / "fourbar.json"
    out = tmp_path / "dir"
    (out / "report.html").mkdir(parents=True)
    cp = run(mlrobot, "report", config, "-o", out)
    assert cp.returncode == 5, cp.stderr
    assert f"{out / 'report.html'}: cannot write: Is a directory" in cp.stderr, cp.stderr

    out = tmp_path / "link"
    out.mkdir()
    target = tmp_path / "target.txt"
    target.write_text("keep me")
    (out / "report.html").symlink_to(target)
    cp = run(mlrobot, "report", config, "-o", out)
    assert cp.returncode == 0, cp.stderr
    assert target.read_text() == "keep me"
    assert not (out / "report.html").is_symlink() and "mlrobot-data" in (out / "report.html").read_text()

    out = tmp_path / "limit"
    out.mkdir()

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (200000, 200000))
        signal.signal(signal.SIGXFSZ, signal.SIG_DFL)  # mlrobot ignores it itself

    cp = run(mlrobot, "report", config, "-o", out, preexec_fn=limit)
    assert cp.returncode == 5, cp.stderr
    assert f"{out / 'report.html'}: cannot write: File too large" in cp.stderr, cp.stderr
    assert sorted(p.name for p in out.iterdir()) == [".mlrobot.lock"]


def test_names_cannot_break_the_page(mlrobot, browser, tmp_path):
    """A robot, link, joint and point named with '</script>' and '<!--': the page still runs and
    shows the names as text."""
    c = json.loads((REPO / "data" / "examples" / "four_bar.json").read_text())
    evil = "</script><!--<script>document.body.dataset.state='broken'</script>"
    c["name"] = evil
    c["points"][0]["name"] = "P" + evil
    path = tmp_path / "evil.json"
    path.write_text(json.dumps(c))
    out = tmp_path / "out"
    cp = run(mlrobot, "report", path, "-o", out)
    assert cp.returncode == 0, cp.stderr
    page = open_page(browser, out / "report.html")
    assert page.inner_text("#title") == evil
    assert page.evaluate("window.mlrobotReport.data.meta.model.points[0].name") == "P" + evil
    assert page.title() == "mlrobot report: " + evil
    page.close()


def test_signal_writes_no_report(mlrobot, tmp_path):
    """SIGTERM during `report` of a long run: exit 143, no report.html and no temporary."""
    out = tmp_path / "out"
    config = thesis_long(tmp_path, 5_000_000, 1e-7)  # about 25 s of steps: the signal comes first
    p = subprocess.Popen([str(mlrobot), "report", str(config), "-o", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # The lock file appears when the output directory is opened, before the first step.
    for _ in range(600):
        if (out / ".mlrobot.lock").exists() or p.poll() is not None:
            break
        subprocess.run(["sleep", "0.05"])
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "stopped by signal 15" in err and "report.html was not written" in err, err
    assert sorted(x.name for x in out.iterdir()) == [".mlrobot.lock"]


def test_plots_without_webgl(mlrobot, playwright, tmp_path):
    """A browser without WebGL: the view says why it is missing, the plots and summary work."""
    out = tmp_path / "out"
    cp = run(mlrobot, "report", REPO / "data" / "kulkarni1985" / "config.json", "-o", out)
    assert cp.returncode == 0, cp.stderr
    b = playwright.chromium.launch(executable_path=chromium_path(), chromium_sandbox=False,
                                   args=CHROMIUM_ARGS[:6] + ["--disable-webgl", "--disable-3d-apis"])
    try:
        page = open_page(b, out / "report.html")
        assert "WebGL" in page.evaluate("document.body.dataset.viewError")
        assert "could not start" in page.inner_text("#view")
        assert page.evaluate("document.querySelectorAll('.uplot').length") > 10
        assert page.evaluate("document.querySelectorAll('#summary tr').length") > 5
    finally:
        b.close()


@pytest.mark.parametrize("config", ["kulkarni1985/config.json", "examples/palletizing_arm.json"])
def test_compare_summary_matches_compare_csv(mlrobot, tmp_path, config):
    """The report's comparison table (peak |effort| with its step, RMS, per actuator and robot)
    against the same extremes computed here from mlrobot compare's compare.csv."""
    out = tmp_path / "out"
    cp = run(mlrobot, "run", REPO / "data" / config, "-o", out, "--report")
    assert cp.returncode == 0, cp.stderr
    cp = run(mlrobot, "compare", REPO / "data" / config, "-o", out)
    assert cp.returncode == 0, cp.stderr
    c = page_data(out / "report.html")["meta"]["compare"]
    header, rows = read_table(out / "compare.csv")
    na = len(c["actuators"])
    steps = len(rows) // na
    for a, act in enumerate(c["actuators"]):
        for robot, column in (("mixed", "effort_mixed"), ("open", "effort_open")):
            col = header.index(column)
            values = [rows[k * na + a][col] for k in range(steps)]
            s = act["summary_" + robot]
            if not act[robot]:
                assert s is None and all(v == "" for v in values)
                continue
            e = [abs(float(v)) for v in values]
            assert s["peak"] == max(e)
            assert s["peak_step"] == 1 + e.index(max(e))
            rms = math.sqrt(sum(x * x for x in e) / len(e))
            assert abs(s["rms"] - rms) <= 1e-12 * max(1.0, rms)
