"""The importers' shared options (issue 22): one `ImportOptions`, built once by the CLI."""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import math
from pathlib import Path

import numpy as np
import pytest

from dicpp.cli import importing
from dicpp.cli.world import main
from dicpp.errors import InputError
from dicpp.world import importers, load
from dicpp.world.importers import (
    THESIS_HEIGHTS_M,
    ImportOptions,
    MapOrigin,
    import_footprints,
    import_geotiff,
    import_ros,
)
from dicpp.world.importers._common import finish

IMPORTERS = (import_geotiff, import_footprints, import_ros)


def _keywords(fn) -> set[str]:
    return {p.name for p in inspect.signature(fn).parameters.values()
            if p.kind is inspect.Parameter.KEYWORD_ONLY}


def test_the_importers_share_no_keyword_but_options():
    kws = [_keywords(fn) for fn in IMPORTERS]
    for n, a in enumerate(kws):
        for b in kws[n + 1:]:
            assert a & b == {"options"}
    for fn in IMPORTERS:
        p = inspect.signature(fn).parameters["options"]
        assert p.kind is inspect.Parameter.KEYWORD_ONLY and p.default == ImportOptions()
    # every shared field lives in the options, none is left as an importer's keyword
    fields = {f.name for f in dataclasses.fields(ImportOptions)}
    assert fields == {"heights_m", "name", "depot", "split", "unreachable", "alt_amsl", "names"}
    assert not fields & set().union(*kws)


def test_defaults_and_normal_forms():
    o = ImportOptions()
    assert (o.heights_m, o.name, o.depot, o.split, o.unreachable, o.alt_amsl, o.names) == (
        (0.0, 2.0, 4.0, 6.0, 8.0, 10.0), None, None, None, "error", None, None)
    o = ImportOptions(heights_m=np.array([0, 3]), depot=[np.int64(2), 1], split=["row", 4],
                      alt_amsl=120, names={"depot": "--depot"})
    assert o.heights_m == (0.0, 3.0) and type(o.heights_m[1]) is float
    assert o.depot == (2, 1) and o.split == ("row", 4) and o.alt_amsl == 120.0
    assert o == ImportOptions((0, 3), None, (2, 1), ("row", 4), "error", 120.0,
                              {"depot": "--depot"})
    assert hash(o) == hash(ImportOptions((0, 3), None, (2, 1), ("row", 4), "error", 120.0))


def test_names_are_a_read_only_copy():
    names = {"depot": "--depot"}
    o = ImportOptions(names=names)
    names["depot"] = "--elsewhere"
    assert o.names["depot"] == "--depot"
    with pytest.raises(TypeError):
        o.names["depot"] = "--x"
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.depot = (0, 0)


@pytest.mark.parametrize("field, value, says", [
    ("heights_m", "0,2,4", "expected a sequence of metres"),
    ("heights_m", 2.0, "expected a sequence of metres"),
    ("heights_m", [0, "2"], "expected a sequence of metres"),
    ("heights_m", [0, True], "expected a sequence of metres"),
    ("name", "", "expected a non-empty name"),
    ("name", 7, "expected a non-empty name"),
    ("depot", (1, 2, 3), "expected (row, col), two integers"),
    ("depot", (1.5, 2), "expected (row, col), two integers"),
    ("depot", "1,2", "expected (row, col), two integers"),
    ("split", "col=5", "expected ('col', N), ('row', N), 'auto' or None"),
    ("split", ("diag", 5), "expected ('col', N), ('row', N), 'auto' or None"),
    ("split", ("col", 2.5), "expected ('col', N), ('row', N), 'auto' or None"),
    ("unreachable", "fill", "expected 'error' or 'obstacle'"),
    ("alt_amsl", math.nan, "expected metres, a finite number"),
    ("alt_amsl", "120", "expected metres, a finite number"),
])
def test_a_bad_field_is_named_as_the_caller_spells_it(field, value, says):
    with pytest.raises(InputError) as e:
        ImportOptions(**{field: value})
    assert str(e.value).startswith(f"{field}: {says}, got {value!r}")
    with pytest.raises(InputError) as e:
        ImportOptions(**{field: value}, names={field: f"--{field}-flag"})
    assert str(e.value).startswith(f"--{field}-flag: {says}")


def test_bad_names_are_refused():
    with pytest.raises(InputError, match="names: expected a mapping of keywords to names"):
        ImportOptions(names={"depot": 3})
    with pytest.raises(InputError, match="names: expected a mapping"):
        ImportOptions(names=["--depot"])


def test_a_geotiff_takes_its_altitude_from_its_ground_not_alt_amsl(tmp_path):
    # refused before the raster is read: the file need not exist, nor rasterio
    with pytest.raises(InputError) as e:
        import_geotiff(tmp_path / "none.tif", options=ImportOptions(alt_amsl=50.0))
    assert str(e.value) == ("alt_amsl: a GeoTIFF's ground altitude is its ground height in the "
                            "raster's datum; give ground_m (default the raster's minimum)")


# --- the command line builds one ImportOptions from its flags --------------------------

def _recording(monkeypatch):
    """Replace the three importers by fakes that record their calls and import an empty map."""
    calls = []

    def fake(kind):
        def importer(src, *, options, **kw):
            calls.append((kind, src, options, kw))
            occ = np.zeros((len(options.heights_m), 3, 3), bool)
            return finish(occ, 2.0, options=options, default_name="fake", source="fake",
                          origin=MapOrigin(None, 0.0, 0.0))
        return importer

    for kind in ("geotiff", "footprints", "ros"):
        monkeypatch.setattr(importers, f"import_{kind}", fake(kind))
    built = []
    real = ImportOptions

    def counting(*a, **kw):
        built.append(real(*a, **kw))
        return built[-1]

    monkeypatch.setattr(importers, "ImportOptions", counting)
    return calls, built


def test_the_cli_hands_every_importer_one_value_built_from_its_flags(tmp_path, monkeypatch):
    calls, built = _recording(monkeypatch)
    shared = ["--heights", "0,2,4", "--depot", "2,1", "--name", "yard",
              "--unreachable", "obstacle"]
    geo = ["--alt-amsl", "120.5"]
    runs = [["geotiff", "dsm.tif", "--ground", "3"],
            ["footprints", "b.geojson", "--cell", "1.5", *geo],
            ["ros", "a.yaml", "b.yaml", "c.yaml", "--lat", "45.5", "--lon", "9.25", *geo]]
    for n, run in enumerate(runs):
        out = tmp_path / f"out{n}"
        assert main(["import", *run, *shared, "--out", str(out)]) == 0
        assert len(built) == n + 1                     # one value per run
        kind, _, options, _ = calls[-1]
        assert kind == run[0] and options is built[-1]
        assert load(out).name == "yard" and load(out).depot == (2, 1)
    want = ImportOptions(heights_m=(0.0, 2.0, 4.0), name="yard", depot=(2, 1), split=None,
                         unreachable="obstacle", names=importing.FLAGS)
    assert [c[2] for c in calls] == [want, dataclasses.replace(want, alt_amsl=120.5),
                                     dataclasses.replace(want, alt_amsl=120.5)]
    # the format's own flags go to their keywords, not into the options
    assert calls[0][3] == {"roof_bottom": None, "ground_m": 3.0}
    assert calls[1][3]["cell_m"] == 1.5
    assert (calls[2][3]["lat"], calls[2][3]["lon"], calls[2][3]["yaw_deg"]) == (45.5, 9.25, None)


def test_the_cli_defaults_are_the_importers_defaults(tmp_path, monkeypatch):
    calls, _ = _recording(monkeypatch)
    assert main(["import", "ros", "m.yaml", "--out", str(tmp_path / "lab")]) == 0
    assert calls[0][2] == ImportOptions(name="lab", names=importing.FLAGS)
    assert calls[0][2].heights_m == THESIS_HEIGHTS_M


def _parsers() -> dict[str, argparse.ArgumentParser]:
    top = argparse.ArgumentParser()
    importing.add_import_parser(top.add_subparsers())
    imp = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    src = next(a for a in imp.choices["import"]._actions
               if isinstance(a, argparse._SubParsersAction))
    return dict(src.choices)


def test_flags_name_only_options_and_keywords_the_cli_sets():
    flags = {opt for p in _parsers().values() for a in p._actions for opt in a.option_strings}
    fields = {f.name for f in dataclasses.fields(ImportOptions)} - {"names"}
    keywords = set().union(*(_keywords(fn) for fn in IMPORTERS)) - {"options"}
    assert set(importing.FLAGS) <= fields | keywords
    assert fields <= set(importing.FLAGS)                  # every shared option has its flag
    assert set(importing.FLAGS.values()) <= flags          # and that flag exists
    args = argparse.Namespace(heights=None, name=None, out=Path("somewhere", "map"),
                              depot=None, split=None, unreachable="error")
    assert importing.import_options(args).names == importing.FLAGS
