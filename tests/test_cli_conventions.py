"""The command line's conventions, run as a user meets them (a subprocess of the command).

``--version`` (``dicpp plan --version`` is dicpp's, not Hydra's), ``-q`` / ``-v``, log
lines on stderr and results on stdout, Hydra's own logging switches without a
traceback, help texts without reStructuredText markup (dicpp/cli/_help.py,
dicpp/cli/_logs.py, conf/hydra/job_logging/dicpp.yaml).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from dicpp.cli._help import plain_text

ROOT = Path(__file__).resolve().parents[1]
DICPP = (sys.executable, "-m", "dicpp.cli")
RUN_PY = (sys.executable, str(ROOT / "run.py"))
#: One small job: map A, one height pair (a few seconds once the kernels are cached).
SMALL = ("env=A", "fov=85", "merge=2", "heights.single=1", "heights.two=1")
#: What a Hydra job log line looks like (conf/hydra/job_logging/dicpp.yaml).
LOG_LINE = re.compile(r"^\[[0-9-]+ [0-9:,]+\]\[dicpp\.[a-z_.]+\]\[(INFO|DEBUG|WARNING)\]", re.M)


def _run(*args: str, cwd: Path, exe=DICPP, env: dict | None = None):
    full = {k: v for k, v in os.environ.items() if k != "DICPP_LOG_LEVEL"} | (env or {})
    return subprocess.run([*exe, *args], capture_output=True, text=True, cwd=cwd, env=full,
                          timeout=600)


def _project_version() -> str:
    """The version pyproject.toml declares (read here, not through dicpp.__version__)."""
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["project"]["version"]


@pytest.fixture(scope="module", autouse=True)
def shared_stage_cache(tmp_path_factory):
    """One stage cache for the module's small plans (each plans the same job afresh)."""
    saved = os.environ.get("DICPP_CACHE")
    os.environ["DICPP_CACHE"] = str(tmp_path_factory.mktemp("stage-cache"))
    yield
    if saved is None:
        del os.environ["DICPP_CACHE"]
    else:
        os.environ["DICPP_CACHE"] = saved


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """One small plan with the default logging: (the finished process, its job folder)."""
    cwd = tmp_path_factory.mktemp("planned")
    out = _run("plan", *SMALL, "export=geojson", cwd=cwd)
    assert out.returncode == 0, out.stderr[-3000:]
    (job,) = (cwd / "results" / "runs" / "default").iterdir()
    return out, job


# -- 1. --version -------------------------------------------------------------------------


@pytest.mark.parametrize("args", [["--version"], ["plan", "--version"],
                                  ["campaign", "--version"], ["-q", "--version"]])
def test_version_prints_dicpps_version(tmp_path, args):
    out = _run(*args, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout == f"dicpp {_project_version()}\n"   # not "Hydra 1.3.x"
    assert out.stderr == ""
    assert not (tmp_path / "results").exists()


# -- 2. -q / -v and Hydra's logging switches ------------------------------------------------


def test_quiet_plan_prints_the_results_and_no_log_line(tmp_path):
    out = _run("-q", "plan", *SMALL, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stderr == ""
    assert "A-fov85-merge2-s1-t1: best " in out.stdout
    # the file log keeps the warnings and errors only
    (log,) = (tmp_path / "results" / "runs" / "default").glob("*/run.log")
    assert "planning A at 85 deg" not in log.read_text()


def test_verbose_plan_logs_the_debugging_lines(tmp_path):
    out = _run("-v", "plan", *SMALL, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    debug = [ln for ln in out.stderr.splitlines() if "][DEBUG] - " in ln]
    assert any("configuration hash" in ln for ln in debug), out.stderr[-3000:]
    assert "[DEBUG]" not in out.stdout


def test_quiet_and_verbose_together_are_refused(tmp_path):
    out = _run("-q", "-v", "show", "A", cwd=tmp_path)
    assert out.returncode == 2
    assert "not allowed with argument" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "A.png").exists()


@pytest.mark.slow  # a sweep starts its worker processes
def test_quiet_campaign_silences_hydras_lines_too(tmp_path):
    out = _run("-q", "campaign", *SMALL, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stderr == ""
    assert out.stdout.startswith("A-fov85-merge2-s1-t1: best "), out.stdout


@pytest.mark.parametrize("exe, switch", [
    (DICPP + ("plan",), "hydra/job_logging=disabled"),
    (RUN_PY, "hydra/job_logging=disabled"),
    pytest.param(DICPP + ("plan",), "hydra/job_logging=none", marks=pytest.mark.slow),
    pytest.param(DICPP + ("plan",), "hydra/hydra_logging=disabled", marks=pytest.mark.slow),
])
def test_hydras_logging_switches_work(tmp_path, exe, switch):
    """``hydra/job_logging=disabled`` ended in a traceback (the file handler's filename
    was merged into a logging config without that handler)."""
    out = _run(*SMALL, switch, cwd=tmp_path, exe=exe)
    assert "Traceback" not in out.stderr, out.stderr[-3000:]
    assert out.returncode == 0, out.stderr[-3000:]
    assert "A-fov85-merge2-s1-t1: best " in out.stdout
    assert not LOG_LINE.search(out.stdout)
    if switch == "hydra/job_logging=disabled":
        assert not LOG_LINE.search(out.stderr), out.stderr[-3000:]


@pytest.mark.slow  # one more job started (apply_level's doctest covers the check itself)
def test_a_log_level_that_is_none_is_refused_in_one_line(tmp_path):
    out = _run(*SMALL, cwd=tmp_path, exe=RUN_PY, env={"DICPP_LOG_LEVEL": "loud"})
    assert out.returncode == 2
    assert out.stderr.splitlines() == [
        "error: DICPP_LOG_LEVEL=loud: not a log level; use one of DEBUG, INFO, WARNING, ERROR"]


# -- 3. logs on stderr, results on stdout -----------------------------------------------------


def test_plan_logs_on_stderr_and_in_run_log_results_on_stdout(planned):
    out, job = planned
    assert "A-fov85-merge2-s1-t1: best " in out.stdout and "rows.parquet" in out.stdout
    assert not LOG_LINE.search(out.stdout), out.stdout
    assert "[HYDRA]" not in out.stdout
    assert LOG_LINE.search(out.stderr) and "planning A at 85 deg" in out.stderr
    assert "planning A at 85 deg" in (job / "run.log").read_text()


@pytest.mark.slow  # a sweep starts its worker processes
def test_campaign_logs_on_stderr_results_on_stdout(tmp_path):
    out = _run("campaign", *SMALL, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.splitlines()[0].startswith("A-fov85-merge2-s1-t1: best "), out.stdout
    assert len(out.stdout.splitlines()) == 1
    assert "[HYDRA] Launching jobs" in out.stderr and "planning A at 85 deg" in out.stderr


@pytest.mark.parametrize("quiet", [False, True])
def test_export_logs_on_stderr_results_on_stdout(planned, tmp_path, quiet):
    _, job = planned
    out = _run(*(["-q"] if quiet else []), "export", str(job), "--formats", "geojson",
               "--out", str(tmp_path / "m"), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == f"geojson: {tmp_path / 'm' / 'mission.geojson'}"
    assert lines[1].startswith("row A|85|merge2|1|1|0: estimated flight ")
    assert len(lines) == 2
    if quiet:
        assert out.stderr == ""
    else:
        assert out.stderr.startswith("exported A|85|merge2|1|1|0 "), out.stderr


# -- 4. help texts without markup -------------------------------------------------------------


@pytest.mark.parametrize("args", [
    [], ["plan"], ["campaign"], ["show"], ["import"], ["import", "geotiff"],
    ["import", "footprints"], ["import", "ros"], ["report"], ["export"], ["tutorial"],
])
def test_help_texts_are_plain_text(tmp_path, args):
    out = _run(*args, "--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("usage: dicpp" + "".join(f" {a}" for a in args)), out.stdout
    assert "`" not in out.stdout, out.stdout
    assert not re.search(r":[a-z]+:", out.stdout), out.stdout
    assert "::" not in out.stdout


@pytest.mark.parametrize("text, plain", [
    ("The ``dicpp`` command", "The dicpp command"),
    ("see `dicpp.cli.world` (also ``python -m dicpp.world``)",
     "see dicpp.cli.world (also python -m dicpp.world)"),
    (":func:`dicpp.world.load` and :py:class:`~dicpp.errors.InputError`",
     "dicpp.world.load and InputError"),
    ("`~dicpp.world.mapfolder.save`", "save"),
    ("Usage::\n\n    dicpp plan", "Usage:\n\n    dicpp plan"),
    ("**bold** stays a word, 2 * 3 stays", "bold stays a word, 2 * 3 stays"),
    ("C:\\path and a time 12:30 stay", "C:\\path and a time 12:30 stay"),
    ("no markup at all", "no markup at all"),
])
def test_plain_text_strips_the_markup(text, plain):
    assert plain_text(text) == plain


def test_exports_warning_goes_to_stderr(planned, monkeypatch, capsys):
    """A blocked takeoff is a warning: stderr, while stdout keeps the files and the row."""
    from dicpp.campaign import export
    from dicpp.cli import main

    _, job = planned
    done = export.ExportResult(row_key="A|85|merge2|1|1|0", paths={"plan": Path("m.plan")},
                               takeoff_free=False, warnings=("the takeoff column is blocked",),
                               flight_s=12.0)
    monkeypatch.setattr(export, "export_job", lambda *a, **k: done)
    assert main(["export", str(job)]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == ["plan: m.plan", "row A|85|merge2|1|1|0: estimated flight 12 s"]
    assert err == "warning: the takeoff column is blocked\n"
