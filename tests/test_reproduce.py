"""``pyfric reproduce`` (issue 14): notebooks run concurrently, each kernel told
its share of the cores, claims gathered in the notebooks' order, no kernel
warnings, a clear error outside a clone; the notebooks' helpers."""

import json
import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from pyfric import cli, reproduction
from pyfric.sweeps import WORKERS_ENV

# Each tiny notebook records when it ran and what it was told, waits (up to
# 30 s) until its partner notebook, if any, has started (so two notebooks
# only pass together if they run at the same time), and states one claim.
_CELL = """\
import json, os, time
from pyfric.reproduction import claim, report
log = {log!r}
start = time.time()
open(os.path.join(log, "{name}.started"), "w").close()
while {partner!r} and not os.path.exists(os.path.join(log, "{partner}.started")):
    assert time.time() < start + 30, "{partner} did not run at the same time"
    time.sleep(0.02)
time.sleep({sleep})
info = {{"start": start, "end": time.time(), "workers": os.environ.get("{env}"),
        "figures": os.environ.get("PYFRIC_FIGURE_DIR")}}
with open(os.path.join(log, "{name}.json"), "w") as fh:
    json.dump(info, fh)
report(claim("{name}", "a claim of {name}", "1", "{value}", {value} == 1))
"""


def _notebooks(folder: Path, log: Path, specs) -> None:
    folder.mkdir()
    log.mkdir(exist_ok=True)
    for name, sleep, value, *partner in specs:
        src = _CELL.format(sleep=sleep, env=WORKERS_ENV, log=str(log), name=name, value=value,
                           partner=partner[0] if partner else "")
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(src)])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                     "language": "python"}
        nbformat.write(nb, folder / f"{name}.ipynb")


def _ran(log: Path, name: str) -> dict:
    return json.loads((log / f"{name}.json").read_text())


@pytest.fixture
def no_workers_env(monkeypatch):
    monkeypatch.delenv(WORKERS_ENV, raising=False)


def test_notebooks_run_at_once_quietly_with_their_share_of_the_cores(
        tmp_path, capfd, no_workers_env):
    folder, log, out = tmp_path / "nb", tmp_path / "log", tmp_path / "out"
    # a_fast and b_slow wait for each other: they pass only if run at once
    _notebooks(folder, log, [("a_fast", 0.0, 1, "b_slow"), ("b_slow", 1.0, 1, "a_fast"),
                             ("c_mid", 0.0, 1)])
    claims = reproduction.run(folder, out, jobs=2)
    text = capfd.readouterr()
    # one line per notebook as it finishes, then the table, then the total
    lines = text.out.splitlines()
    assert sum(line.endswith("s wall  ok") for line in lines) == 3
    assert lines[-1].startswith("3 notebooks, 3 claims (0 not reproduced) in ")
    assert lines[-1].endswith("2 at a time")
    # nothing from the kernels: no transport warning, no log lines
    assert "WARNING" not in text.err and "IPKernelApp" not in text.err, text.err
    assert "without encryption" not in text.out + text.err
    # two ran at once (a_fast and b_slow met), and c_mid only after a slot was free
    a, b, c = (_ran(log, n) for n in ("a_fast", "b_slow", "c_mid"))
    assert a["start"] < b["end"] and b["start"] < a["end"]
    assert c["start"] >= min(a["end"], b["end"])
    # each kernel was told its share of the cores, and where figures go
    share = str(max(1, (os.cpu_count() or 1) // 2))
    assert {_ran(log, n)["workers"] for n in ("a_fast", "b_slow", "c_mid")} == {share}
    assert _ran(log, "a_fast")["figures"] == str(out.resolve())
    # the claims in the notebooks' order, whatever order they finished in
    assert [c.figure for c in claims] == ["a_fast", "b_slow", "c_mid"]
    written = [json.loads(line)["figure"] for line in (out / "claims.jsonl").read_text().splitlines()]
    assert written == ["a_fast", "b_slow", "c_mid"]
    table = (folder / "README.md").read_text()
    assert "| a_fast | a claim of a_fast | 1 | 1 | yes |" in table
    assert table.index("a_fast") < table.index("b_slow") < table.index("c_mid")
    # the notebooks' kernels left no socket files behind
    assert sorted(p.name for p in folder.iterdir()) == [
        "README.md", "a_fast.ipynb", "b_slow.ipynb", "c_mid.ipynb"]


def test_one_job_runs_one_notebook_at_a_time(tmp_path, capfd, no_workers_env):
    folder, log, out = tmp_path / "nb", tmp_path / "log", tmp_path / "out"
    _notebooks(folder, log, [("a", 0.5, 1), ("b", 0.5, 1)])
    reproduction.run(folder, out, jobs=1)
    a, b = _ran(log, "a"), _ran(log, "b")
    assert a["end"] <= b["start"] or b["end"] <= a["start"]
    assert {a["workers"], b["workers"]} == {str(os.cpu_count() or 1)}
    assert capfd.readouterr().out.splitlines()[-1].endswith("1 at a time")


def test_a_claim_not_met_fails_and_keeps_the_table(tmp_path, capfd, no_workers_env):
    folder, log, out = tmp_path / "nb", tmp_path / "log", tmp_path / "out"
    _notebooks(folder, log, [("good", 0.0, 1), ("bad", 0.0, 2)])
    readme = folder / "README.md"
    readme.write_text("# Reproduction\n")
    status = cli.main(["reproduce", "--notebooks", str(folder), "--out", str(out),
                       "--update"])
    text = capfd.readouterr()
    assert status == 1
    assert "bad.ipynb" in text.out and "FAILED" in text.out
    assert "not reproduced: ['a claim of bad']" in text.err
    assert "\x1b[" not in text.err  # the traceback without its terminal colours
    assert readme.read_text() == "# Reproduction\n"  # a failed run writes no table
    good = nbformat.read(folder / "good.ipynb", as_version=4)  # --update: outputs back
    assert "a claim of good" in good.cells[0].outputs[0]["text"]


def test_outside_a_clone_says_where_the_notebooks_are(tmp_path):
    # as a user runs it: the command, in a folder without reproduce/
    done = subprocess.run([sys.executable, "-m", "pyfric.cli", "reproduce"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert "reproduce/ folder of the pyfric repository" in done.stderr
    assert "--notebooks DIR" in done.stderr
    assert list(tmp_path.iterdir()) == []  # nothing written (no out/figures)


def test_empty_notebooks_folder_and_bad_jobs_are_refused(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli.main(["reproduce", "--notebooks", str(empty), "--out", str(tmp_path / "o")]) == 2
    assert "--notebooks DIR" in capsys.readouterr().err
    _notebooks(tmp_path / "nb", tmp_path / "log", [("a", 0.0, 1)])
    assert cli.main(["reproduce", "--notebooks", str(tmp_path / "nb"), "--jobs", "0"]) == 2
    assert "--jobs must be an integer >= 1" in capsys.readouterr().err


def test_below_reports_rounding_level_errors_stably():
    assert reproduction.below(3e-16, 1e-12) == "< 1e-12"
    assert reproduction.below(0.0, 1e-9) == "< 1e-09"
    assert reproduction.below(1e-12, 1e-12) == "1.0e-12"  # at the bound: the value
    assert reproduction.below(2.5e-3, 1e-12) == "2.5e-03"


def test_use_style_sets_the_notebooks_style():
    mpl = pytest.importorskip("matplotlib")
    with mpl.rc_context():
        reproduction.use_style()
        for key, value in reproduction.STYLE.items():
            got = mpl.rcParams[key]
            assert (list(got) if isinstance(got, list) else got) == (
                list(value) if isinstance(value, tuple) else value), key
