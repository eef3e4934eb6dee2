"""The ``dicpp`` command (dicpp/cli/): help, dispatch, errors (the real install: test_install)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from dicpp.cli import CONF_DIR, main

ROOT = Path(__file__).resolve().parents[1]
SUBCOMMANDS = ("plan", "campaign", "show", "import", "report", "publish", "export")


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
    ("report", ["--out", "--dpi", "--tour-dpi", "--no-tours", "--raw"]),
    ("publish", ["runs_dir", "raw_dir", "CAMPAIGN"]),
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
    merges = "merge: 1, 1+opt, 2, 2+opt, lawnmower, survey_hybrid, tsp_union, whole_map"
    family = ", ".join(f"F{i:02d}" for i in range(30))  # the generated family's members
    for line in (f"env: A, B, C, {family}, custom", "fov: 60, 85", merges,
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


@pytest.mark.parametrize("sub", ["show", "import", "report", "publish", "export"])
def test_each_subcommand_names_itself_as_invoked(capsys, sub):
    """``dicpp report --help`` says ``usage: dicpp report``, not ``python -m dicpp.report``."""
    with pytest.raises(SystemExit):
        main([sub, "--help"])
    usage = capsys.readouterr().out.splitlines()[0]
    assert usage.startswith(f"usage: dicpp {sub} "), usage


@pytest.mark.parametrize("module, sub", [("dicpp.world", "show"), ("dicpp.report", None),
                                         ("dicpp.campaign.export", None)])
def test_the_module_commands_name_themselves_as_invoked(tmp_path, module, sub):
    """The ``python -m`` aliases keep working and keep their own name in the help."""
    out = _run([*(sub and [sub] or []), "--help"], tmp_path, exe=(sys.executable, "-m", module))
    assert out.returncode == 0, out.stderr
    want = f"usage: python -m {module}" + (f" {sub}" if sub else "") + " "
    assert out.stdout.startswith(want), out.stdout[:200]


def test_a_module_command_refuses_in_one_line(tmp_path):
    out = _run(["show", "nowhere"], tmp_path, exe=(sys.executable, "-m", "dicpp.world"))
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.splitlines() == [
        "error: nowhere: not a built-in map (A, B, C, F00..F29) nor an existing map folder or "
        ".npz file"]


def test_the_module_aliases_are_only_aliases():
    """Every command is implemented under dicpp/cli/: a ``__main__`` elsewhere imports one
    ``main`` from there and runs it (nothing else)."""
    import ast

    for path in sorted((ROOT / "dicpp").rglob("__main__.py")):
        if path.parent.name == "cli":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imports = [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]
        assert [(n.module, [a.name for a in n.names]) for n in imports] == [
            (imports[0].module, ["main"])], path
        assert imports[0].module.startswith("dicpp.cli."), path
        assert len(tree.body) == 3, path     # docstring, the import, the __name__ guard


def test_a_refusal_of_the_dispatcher_is_one_line(monkeypatch, capsys):
    """Hydra missing: ``dicpp plan`` says so in one line and exits 2 (via `refusing`)."""
    monkeypatch.setitem(sys.modules, "hydra", None)
    assert main(["plan", "env=B"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: dicpp plan: cannot import Hydra") and err.count("\n") == 1

