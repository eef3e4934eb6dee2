"""A refused run leaves nothing behind and says why in one line (run.py, `Preflight`).

Each case runs ``python run.py`` for real: an unknown option or key, a value out of
range, a map refused inside the job (after Hydra made its folder), a pre-existing job
folder that must come out exactly as it was, a sweep with a refused job, a sweep with
a job that fails while the others finish, and the debug switch.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dicpp.campaign.store import load
from dicpp.errors import MapFormatError, PlanningError

ROOT = Path(__file__).resolve().parents[2]


import dicpp.cli._lines as LINES  # noqa: E402
import dicpp.cli.hydra_app as APP  # noqa: E402


def choices(group: str) -> str:
    """The options of a config group, read from conf/ (independently of Hydra).

    The env group has the generated family's members too (F00..F29, registered from
    dicpp.world.family, not files)."""
    names = [p.stem for p in (ROOT / "conf" / group).glob("*.yaml")]
    if group == "env":
        names += [f"F{i:02d}" for i in range(30)]
    return ", ".join(sorted(names))


def lines(res) -> list[str]:
    return [ln for ln in res.stderr.splitlines() if ln.strip()]


@pytest.mark.parametrize(
    "args, expected",
    [
        (["merge=7"], "error: merge=7: no such option; the options of merge are "
                      + choices("merge")),
        (["env=Z"], f"error: env=Z: no such option; the options of env are {choices('env')}"),
        (["fov.alpah_deg=60"], "error: Could not override 'fov.alpah_deg'.; "
                               "Key 'alpah_deg' not in 'FovConfig'"),
        (["fov.alpha_deg=95"], "error: fov.alpha_deg: half apex angle must be in (0, 90) degrees, "
                               "got 95.0"),
        (["env=custom", "env.path=/no/such/map"], "error: env.path: '/no/such/map' does not exist"),
        (["merge=["], "error: merge=[: cannot parse it (no viable alternative at input '[')"),
        (["-m", "merge=1,7"], "error: 1 of 2 jobs refused, nothing was run:"),
    ],
)  # fmt: skip
def test_refused_configuration_is_one_line_and_creates_nothing(run_py, tmp_path, args, expected):
    out = tmp_path / "out"
    res = run_py(*args, f"paths.results_dir={out}")
    assert res.returncode == 2, res.stderr
    got = lines(res)
    assert got[0] == expected
    if args[0] == "-m":  # one line per refused job, naming what differs
        assert got[1:] == [
            f"  merge='7': merge=7: no such option; the options of merge are {choices('merge')}"
        ]
    else:
        assert len(got) == 1
    assert "Traceback" not in res.stdout + res.stderr and "HYDRA_FULL_ERROR" not in res.stderr
    assert not out.exists()


def test_a_map_refused_inside_the_job_leaves_nothing(run_py, tmp_path, bad_map):
    out = tmp_path / "out"
    res = run_py("env=custom", f"env.path={bad_map}", f"paths.results_dir={out}")
    assert res.returncode == 2
    assert lines(res) == [
        f"error: {bad_map / 'map.yaml'}: unknown field 'bogus'; known fields are "
        + str(sorted(_yaml_keys()))
    ]
    assert not out.exists()  # the job folder Hydra made, and its parents, are gone


def _yaml_keys():
    from dicpp.world._fields import YAML_KEYS

    return YAML_KEYS


def test_a_refused_rerun_restores_an_existing_job_folder_exactly(run_py, tmp_path, bad_map):
    job = tmp_path / "out" / "runs" / "default" / "bad-fov85-merge2"
    (job / ".hydra").mkdir(parents=True)
    before = {
        "rows.parquet": b"results of an earlier run",
        ".hydra/config.yaml": b"the earlier config\n",
        "run.log": b"the earlier log\n",
        "notes.txt": b"the user's own file\n",
    }
    for rel, data in before.items():
        (job / rel).write_bytes(data)
    res = run_py("env=custom", f"env.path={bad_map}", f"paths.results_dir={tmp_path / 'out'}")
    assert res.returncode == 2 and len(lines(res)) == 1
    after = {p.relative_to(job).as_posix(): p.read_bytes() for p in job.rglob("*") if p.is_file()}
    assert after == before


@pytest.mark.slow
def test_a_failing_job_in_a_sweep_the_others_finish(run_py, tmp_path, hand_map, bad_map):
    out = tmp_path / "out"
    res = run_py("-m", "env=custom", f"env.path={hand_map},{bad_map}", "merge=1,2",
                 f"paths.results_dir={out}")  # fmt: skip
    assert res.returncode == 1
    assert "Traceback" not in res.stdout + res.stderr
    reason = f"{bad_map / 'map.yaml'}: unknown field 'bogus'"
    summary = res.stderr[res.stderr.index("error: 2 of 4 jobs failed:"):].splitlines()
    assert len(summary) == 3 and summary[0] == "error: 2 of 4 jobs failed:"
    assert sorted(ln.split(": ", 1)[0] for ln in summary[1:]) == [
        "  bad-fov85-merge1", "  bad-fov85-merge2"
    ]
    assert all(reason in ln for ln in summary[1:])
    sweep = out / "runs" / "default"
    assert sorted(p.name for p in sweep.iterdir()) == [
        "hand-fov85-merge1", "hand-fov85-merge2", "multirun.yaml"
    ]  # the refused jobs' folders and the failure records are gone
    rows = load(sweep, done_only=True)
    assert set(rows.job) == {"hand-fov85-merge1", "hand-fov85-merge2"} and len(rows) == 18
    ok = [ln for ln in res.stdout.splitlines() if ln.startswith("hand-fov85-")]
    assert len(ok) == 2


def test_the_debug_switch_shows_the_traceback(run_py, tmp_path, bad_map):
    out = tmp_path / "out"
    res = run_py("env=custom", f"env.path={bad_map}", f"paths.results_dir={out}",
                 env={"DICPP_DEBUG": "1"})  # fmt: skip
    assert res.returncode != 0
    assert "Traceback (most recent call last)" in res.stderr
    assert "dicpp.errors.MapFormatError" in res.stderr


def test_failure_lines():
    refused, is_refused = APP._failure(MapFormatError("m/map.yaml: bad"), "job1", "/r/job1")
    assert (refused, is_refused) == ("job1: m/map.yaml: bad", True)
    line, is_refused = APP._failure(PlanningError("tour left the map"), "job1", "/r/job1")
    assert (line, is_refused) == ("job1: PlanningError: tour left the map", False)
    line, is_refused = APP._failure(KeyError("x"), "job1", "/r/job1")
    assert line == "job1: crashed: KeyError: 'x' (traceback in /r/job1/run.log)"
    assert not is_refused


def test_debug_switch_values(monkeypatch):
    for var in LINES.DEBUG_VARS:
        monkeypatch.delenv(var, raising=False)
    assert not LINES.debugging()
    monkeypatch.setenv("HYDRA_FULL_ERROR", "1")
    assert LINES.debugging()
    monkeypatch.setenv("DICPP_DEBUG", "0")  # what run.py hands its workers: it decides
    assert not LINES.debugging()
    monkeypatch.setenv("DICPP_DEBUG", "1")
    assert LINES.debugging()
