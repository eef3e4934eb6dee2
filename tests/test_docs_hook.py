"""The docs hook (docs/hooks/results.py) serves the pages the code writes under results/.

Of ``results/raw/`` only the index is a page: the job folders below it hold data
(Parquet, ``done.json``, a division's ``division.md``), which the site does not serve;
``results/runs/`` and ``results/cache/`` are not served at all.
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.config import load_config
from mkdocs.structure.files import Files

ROOT = Path(__file__).resolve().parents[1]


def test_the_raw_rows_index_is_served_and_their_job_folders_are_not(tmp_path):
    for rel in ("results/report/README.md", "results/report/charts/a.png",
                "results/raw/README.md", "results/raw/thesis/A-fov85-merge1/done.json",
                "results/raw/beyond/A-fov85-merge2-auto/division.md",
                "results/runs/thesis/x/done.json", "results/cache/x.json",
                "results/report/.tmp.md"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("x")
    (tmp_path / "docs").mkdir()
    # a site of its own beside these results, with the hook as mkdocs.yml loads it
    (tmp_path / "mkdocs.yml").write_text(
        f"site_name: t\nhooks:\n  - {ROOT / 'docs' / 'hooks' / 'results.py'}\n")
    config = load_config(str(tmp_path / "mkdocs.yml"))
    files = config.plugins.on_files(Files([]), config=config)
    assert sorted(f.src_uri for f in files) == [
        "results/raw/README.md", "results/report/README.md", "results/report/charts/a.png"]
