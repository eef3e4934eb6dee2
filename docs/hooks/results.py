"""MkDocs hook: serve the pages the code writes under ``results/`` as pages of the site.

The reports, benchmark pages and studies under ``results/`` are Markdown that dicpp
generates, with relative links to their own tables, charts and figures. Including them
with a snippet would break those relative links (they would resolve against the
including page), and MkDocs' ``docs_dir`` cannot reach outside itself. Adding the files
to the site's file list at their own paths (``results/...``) keeps every relative link
working, and a link or ``nav`` entry to a page the code has not written fails the
``--strict`` build. ``results/runs/`` and ``results/cache/`` (job folders and the
stage cache) are not part of the site. Of ``results/raw/`` (the record of every job in
the repository, `dicpp.campaign.publish`) only its index page is: the job folders
below it are data (Parquet, ``done.json``), not pages.
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File, Files

#: Files of ``results/`` that the generated pages show or link to.
SUFFIXES = {".md", ".png", ".svg", ".jpg", ".pdf", ".tex", ".json", ".csv"}
#: Folders of ``results/`` that hold raw job output and the cache, not pages.
SKIPPED = {"runs", "cache"}
#: Folders of ``results/`` of which only the files directly inside are pages.
SHALLOW = {"raw"}


def on_files(files: Files, config) -> Files:
    """Append every generated page and asset under ``results/`` to the site's files."""
    root = Path(config["config_file_path"]).resolve().parent / "results"
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        if not path.is_file() or path.suffix not in SUFFIXES:
            continue
        if rel.parts[0] in SKIPPED or any(p.startswith(".") for p in rel.parts):
            continue
        if rel.parts[0] in SHALLOW and len(rel.parts) > 2:
            continue
        files.append(File.generated(config, f"results/{rel.as_posix()}",
                                    abs_src_path=str(path)))
    return files
