"""The JSON schemas of the MCAP log's channels, shipped as data in ``schemas/*.json``.

One file per schema, named by the schema's title (its MCAP schema name):
``foxglove.Grid.json``, ``foxglove.SceneUpdate.json``, ``foxglove.Log.json`` and
``dicpp.Timings.json``. They are read once, at import, with `importlib.resources`,
so they travel with the package (``[tool.setuptools.package-data]`` in pyproject.toml)
and the writer registers each one as it is, key order included.

Where they come from. The three ``foxglove.*`` files are Foxglove's published JSON
schemas re-created here: the field names, types, titles, enumerations and bounds of
``Grid``, ``SceneUpdate`` (with ``SceneEntity``, ``LinePrimitive``,
``SpherePrimitive``, ...) and ``Log`` as in the npm package ``@foxglove/schemas``
2.1.0, ``dist/jsonschema`` (the schemas the job logs validate against, 35 of 35
messages; see ``shared/solver-facts.md``), and in ``schemas/jsonschema`` of
github.com/foxglove/schemas. They were transcribed from the earlier wording of those
files and pages (docs.foxglove.dev/docs/visualization/message-schemas): a few
``description`` texts differ from 2.1.0, and Foxglove's ``$comment`` and ``required``
lists are left out (dicpp always writes every field). The files were generated once
from the Python transcription that preceded them, so every log carries the same
schema bytes as before. ``dicpp.Timings`` is dicpp's own schema for ``/timings``.

Examples
--------
>>> list(SCHEMAS)
['foxglove.Grid', 'foxglove.SceneUpdate', 'foxglove.Log', 'dicpp.Timings']
>>> all(schema["title"] == name for name, schema in SCHEMAS.items())
True
>>> sorted(SCHEMAS["foxglove.Log"]["properties"])
['file', 'level', 'line', 'message', 'name', 'timestamp']
"""

from __future__ import annotations

import json
from importlib.resources import files

__all__ = ["SCHEMA_NAMES", "SCHEMAS"]

#: The schemas of the log, in the order of the topic table of `dicpp.io.mcap_log`.
SCHEMA_NAMES = ("foxglove.Grid", "foxglove.SceneUpdate", "foxglove.Log", "dicpp.Timings")


def _load(name: str) -> dict:
    """The JSON schema ``name`` as a dict, keys in file order."""
    text = (files(__package__) / "schemas" / f"{name}.json").read_text(encoding="utf-8")
    return json.loads(text)


#: Schema name -> JSON schema, for every channel of the log.
SCHEMAS: dict[str, dict] = {name: _load(name) for name in SCHEMA_NAMES}
