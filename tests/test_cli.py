"""The ``dicpp`` command (dicpp/cli/): help, dispatch, errors (the real install: test_install.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from dicpp.cli import CONF_DIR, main

ROOT = Path(__file__).resolve().parents[1]
SUBCOMMANDS = ("plan", "campaign", "show", "import", "report", "export")


def _run(args, cwd, env=None, exe=(sys.executable, "-m", "dicpp.cli")):
    return subprocess.run([*exe, *args], capture_output=True, text=True, cwd=cwd, env=env,
                          timeout=600)


def test_the_packaged_configuration_is_the_top_level_conf():
    assert CONF_DIR.samefile(ROOT / "conf")
    assert (CONF_DIR / "config.yaml").is_file()


def test_help_names_every_subcommand(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    for sub in SUBCOMMANDS:
        assert f"    {sub} " in text


def test_an_unknown_subcommand_is_refused(capsys):
    with pytest.raises(SystemExit) as e:
        main(["fly"])
    assert e.value.code == 2 and "invalid choice: 'fly'" in capsys.readouterr().err


@pytest.mark.parametrize("sub, options", [
    ("show", ["--out", "--dpi"]),
    ("import", ["geotiff", "footprints", "ros"]),
    ("report", ["--out", "--dpi", "--tour-dpi", "--no-tours"]),
    ("export", ["--formats", "--row", "--out"]),
])
def test_each_subcommand_lists_its_options(capsys, sub, options):
    with pytest.raises(SystemExit) as e:
        main([sub, "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert all(o in text for o in options), text


def test_plan_help_lists_every_group_and_key(tmp_path):
    out = _run(["plan", "--help"], tmp_path)
    assert out.returncode == 0, out.stderr
    merges = "merge: 1, 1+opt, 2, 2+opt, lawnmower, tsp_union, whole_map"
    for line in ("env: A, B, C, custom", "fov: 60, 85", merges,
                 "agp: exact, greedy, reduced",
                 "alpha_deg: 85.0", "results_dir: results", "seed: 0"):
        assert line in out.stdout, out.stdout


def test_plan_refuses_a_bad_configuration_in_one_line(tmp_path):
    out = _run(["plan", "env=custom", "merge=whole_map"], tmp_path)
    assert out.returncode == 2
    assert out.stderr.startswith("error: ") and "env.path" in out.stderr
    assert not (tmp_path / "results" / "runs" / "default").exists() or not any(
        (tmp_path / "results" / "runs" / "default").iterdir())


def test_show_draws_a_builtin_map(tmp_path, capsys):
    assert main(["show", "A", "--out", str(tmp_path / "A.png")]) == 0
    assert (tmp_path / "A.png").stat().st_size > 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "A.png")


def test_export_writes_the_best_tour_of_a_stored_job_later(tmp_path, capsys):
    assert main(["export", str(tmp_path / "no-such-job")]) == 2
    assert capsys.readouterr().err.startswith("error: ")
