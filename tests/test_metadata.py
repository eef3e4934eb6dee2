"""The distribution's metadata, as setuptools writes it and as pip and PyPI read it.

The core metadata is built by setuptools' own PEP 517 hook (into a temporary folder:
nothing is left in the checkout) and read back with `email.parser` and
`packaging.requirements`, the readers pip uses; the classifiers are checked against
PyPI's list (trove-classifiers), which refuses an upload naming any other.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from email.parser import Parser
from importlib import metadata
from pathlib import Path

import pytest
import trove_classifiers
from packaging.requirements import Requirement

import dicpp

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
#: Extras for the people who develop dicpp, not its users: outside `all`.
DEVELOPER_EXTRAS = {"test", "bench", "docs"}


@pytest.fixture(scope="module")
def core(tmp_path_factory):
    """The METADATA file setuptools builds for this checkout, parsed."""
    out = tmp_path_factory.mktemp("metadata")
    code = ("import sys; from setuptools import build_meta as b; "
            "print(b.prepare_metadata_for_build_wheel(sys.argv[1]))")
    done = subprocess.run([sys.executable, "-c", code, str(out)], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    dist_info = out / done.stdout.strip().splitlines()[-1]
    return Parser().parsestr((dist_info / "METADATA").read_text(encoding="utf-8"))


def test_the_name_is_the_distribution_and_the_import_and_command_stay_dicpp(core):
    assert core["Name"] == dicpp.DISTRIBUTION == PYPROJECT["project"]["name"]
    assert dicpp.DISTRIBUTION != "dicpp"  # taken on the package index by another project
    assert PYPROJECT["project"]["scripts"] == {"dicpp": "dicpp.cli:main"}
    assert PYPROJECT["tool"]["setuptools"]["packages"]["find"]["include"] == ["dicpp*"]


def test_the_licence_is_mit_and_ships_with_the_distribution(core):
    assert core["License-Expression"] == "MIT"
    assert core.get_all("License-File") == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n") and "the dicpp authors" in text
    assert "THE SOFTWARE IS PROVIDED \"AS IS\"" in text


def test_authors_keywords_and_classifiers_are_set_and_real(core):
    assert core["Author"] == "the dicpp authors"
    assert "coverage path planning" in core["Keywords"].split(",")
    classifiers = core.get_all("Classifier")
    assert "Programming Language :: Python :: 3.11" in classifiers
    assert "Topic :: Scientific/Engineering" in classifiers
    unknown = [c for c in classifiers if c not in trove_classifiers.classifiers]
    assert not unknown, f"not on PyPI's list: {unknown}"
    # the SPDX field says the licence; PEP 639 forbids a licence classifier beside it
    assert not [c for c in classifiers if c.startswith("License ::")]


def test_all_gives_every_user_extra_and_no_developer_extra(core):
    extras = set(core.get_all("Provides-Extra"))
    assert extras == set(PYPROJECT["project"]["optional-dependencies"])
    user = extras - DEVELOPER_EXTRAS - {"all"}
    assert user >= {"campaign", "geo"}
    wanted = [Requirement(r) for r in core.get_all("Requires-Dist")]
    of_all = [r for r in wanted if r.marker and r.marker.evaluate({"extra": "all"})
              and not r.marker.evaluate({"extra": ""})]
    # `all` names its own distribution with the user extras (pip resolves it in place)
    assert [(r.name, r.extras) for r in of_all] == [(dicpp.DISTRIBUTION, user)]


def test_the_version_is_the_installed_one_else_the_checkouts(monkeypatch, tmp_path):
    declared = PYPROJECT["project"]["version"]
    assert dicpp.__version__ == declared  # installed (editable) or read from the checkout
    monkeypatch.setattr(dicpp._metadata, "version", lambda name: f"9.{len(name)}")
    assert dicpp._version() == f"9.{len(dicpp.DISTRIBUTION)}"

    def missing(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(dicpp._metadata, "version", missing)
    assert dicpp._version() == declared  # a checkout run through PYTHONPATH
    package = tmp_path / "dicpp"
    package.mkdir()
    monkeypatch.setattr(dicpp, "__file__", str(package / "__init__.py"))
    assert dicpp._version() == "unknown"  # no pyproject.toml beside the package
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "other"\nversion = "3"\n')
    assert dicpp._version() == "unknown"  # another project's
    (tmp_path / "pyproject.toml").write_text("[project\n")
    assert dicpp._version() == "unknown"  # unreadable


def test_install_hints_name_the_distribution():
    assert dicpp.install_hint() == "pip install dicpp-uav"
    assert dicpp.install_hint("all") == "pip install 'dicpp-uav[all]'"
    assert dicpp.install_hint("all").split()[-1].strip("'").startswith(dicpp.DISTRIBUTION)
