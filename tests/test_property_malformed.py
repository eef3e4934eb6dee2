"""Property: malformed input to the map loader and `solve_tsp` raises `DicppError`s only.

hypothesis draws map folders (map.yaml built from arbitrary YAML data over the real
field names, level images from valid PNGs of random modes and sizes, truncated PNGs
and random bytes) and distance matrices (ragged lists, strings, NaN, infinities,
negative and huge numbers, odd shapes and dtypes, odd arguments). Either the input is
accepted (an `Environment`, a `TspResult` whose tour visits every node once) or the
error is a `DicppError` subclass: never a `TypeError`, `KeyError`, `IndexError`, a
numpy or Pillow exception, or a crash.
"""

from __future__ import annotations

import io
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from PIL import Image  # noqa: E402

from dicpp.errors import DicppError  # noqa: E402
from dicpp.tsp import TspResult, solve_tsp  # noqa: E402
from dicpp.world import Environment, load  # noqa: E402
from dicpp.world._fields import YAML_KEYS  # noqa: E402

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])  # fmt: skip

# -- YAML data ----------------------------------------------------------------------------

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**30), 10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.sampled_from(["majority", "any", "error", "obstacle", "zones.png", "h0.png", "../x"]),
)  # fmt: skip
yaml_data = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=5)
    | st.dictionaries(st.one_of(st.text(max_size=6), st.integers(-3, 300)), inner, max_size=5),
    max_leaves=20,
)
small_ints = st.integers(-2, 12)
rect = st.fixed_dictionaries({
    "name": st.text(max_size=3), "type": st.integers(0, 3),
    "rows": st.lists(small_ints, max_size=3), "cols": st.lists(small_ints, max_size=3),
})  # fmt: skip
plausible = st.fixed_dictionaries(
    {"heights_m": st.lists(st.one_of(st.integers(0, 12), st.floats()), max_size=4),
     "cell_m": st.one_of(st.integers(-1, 3), st.floats()),
     "depot": st.lists(small_ints, max_size=3)},
    optional={"zones": st.one_of(st.lists(rect, max_size=3), st.just("zones.png"), yaml_data),
              "types": yaml_data, "names": yaml_data, "downsample": yaml_data,
              "unreachable": scalars, "name": scalars},
)  # fmt: skip
arbitrary = st.dictionaries(st.sampled_from(sorted(YAML_KEYS)), yaml_data, max_size=8)
map_yaml = st.one_of(
    plausible.map(lambda d: yaml.safe_dump(d)),
    arbitrary.map(lambda d: yaml.safe_dump(d)),
    yaml_data.map(lambda d: yaml.safe_dump(d)),
    st.text(max_size=80),
    st.binary(max_size=80).map(lambda b: b.decode("latin-1")),
)

# -- images -------------------------------------------------------------------------------

MODES = ["1", "L", "LA", "P", "RGB", "RGBA", "I;16", "I", "F"]


@st.composite
def png_bytes(draw) -> bytes:
    kind = draw(st.sampled_from(["png", "png", "png", "truncated", "junk", "empty"]))
    if kind == "junk":
        return draw(st.binary(max_size=64))
    if kind == "empty":
        return b""
    h, w = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    mode = draw(st.sampled_from(MODES))
    arr = np.asarray(draw(st.lists(st.integers(0, 255), min_size=h * w, max_size=h * w)))
    arr = arr.reshape(h, w).astype(np.uint8)
    im = Image.fromarray(arr, "L")
    if mode == "I;16":
        im = Image.fromarray(arr.astype(np.uint16) * 257)
    elif mode != "L":
        im = im.convert(mode)
    buf = io.BytesIO()
    im.save(buf, format="TIFF" if mode in ("I", "F") else "PNG")
    data = buf.getvalue()
    if kind == "truncated":
        data = data[: draw(st.integers(0, len(data) - 1))]
    return data


folders = st.fixed_dictionaries(
    {"yaml": map_yaml, "levels": st.lists(png_bytes(), min_size=0, max_size=4),
     "zones": st.one_of(st.none(), png_bytes())},
)  # fmt: skip


def _write(folder: Path, spec: dict) -> None:
    folder.mkdir()
    (folder / "map.yaml").write_text(spec["yaml"], encoding="utf-8", errors="surrogateescape")
    for k, data in enumerate(spec["levels"]):
        (folder / f"h{k}.png").write_bytes(data)
    if spec["zones"] is not None:
        (folder / "zones.png").write_bytes(spec["zones"])


@SETTINGS
@given(spec=folders)
def test_the_map_loader_raises_only_dicpp_errors(spec):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "m"
        _write(folder, spec)
        try:
            env = load(folder)
        except DicppError as e:
            assert str(e) and "\n" not in str(e).strip()
        else:
            assert isinstance(env, Environment)


# -- distance matrices --------------------------------------------------------------------

entries = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**20), 10**20),
    st.floats(0, 1e6), st.text(max_size=3), st.none(), st.booleans(), st.complex_numbers(),
)  # fmt: skip


@st.composite
def matrices(draw):
    kind = draw(st.sampled_from(["square", "symmetric", "ragged", "array", "scalar", "3d"]))
    n = draw(st.integers(0, 6))
    if kind == "ragged":
        return draw(st.lists(st.lists(entries, max_size=6), max_size=6))
    if kind == "scalar":
        return draw(entries)
    if kind == "3d":
        return np.zeros((n, n, draw(st.integers(0, 2))))
    cells = draw(st.lists(entries if kind == "square" else st.floats(0, 1e3),
                          min_size=n * n, max_size=n * n))  # fmt: skip
    if kind == "array":
        dtype = draw(st.sampled_from([np.float64, np.float32, np.int64, np.uint8, bool, object]))
        try:
            return np.array(cells, dtype=dtype).reshape(n, n)
        except (TypeError, ValueError, OverflowError):
            return np.array(cells, dtype=object).reshape(n, n)
    rows = [cells[i * n:(i + 1) * n] for i in range(n)]
    if kind == "symmetric":
        rows = [[rows[min(i, j)][max(i, j)] for j in range(n)] for i in range(n)]
    return rows


methods = st.one_of(st.sampled_from(["local", "certified", "heuristic", "highs", "nope", ""]),
                    st.integers())
# Any seed: an integer is used, anything else is refused with a TspInputError.
seeds = st.one_of(st.integers(-5, 2**70), st.booleans(), st.floats(), st.text(max_size=3))
limits = st.one_of(st.none(), st.floats(allow_nan=True), st.integers(-2, 5))
starts = st.one_of(st.none(), st.lists(st.integers(-2, 8), max_size=8), st.text(max_size=3))
tsp_args = st.fixed_dictionaries(
    {}, optional={"method": methods, "seed": seeds, "time_limit": limits, "start": starts}
)


@SETTINGS
@given(D=matrices(), kw=tsp_args)
def test_solve_tsp_raises_only_dicpp_errors(D, kw):
    try:
        res = solve_tsp(D, **kw)
    except DicppError as e:
        assert str(e)
    else:
        assert isinstance(res, TspResult)
        n = np.asarray(D, dtype=float).shape[0]
        assert sorted(res.order.tolist()) == list(range(n)) and res.order[0] == 0
        assert math.isfinite(res.cost) or res.cost == math.inf


@pytest.mark.parametrize("seed", [0.0, "0", True])
def test_solve_tsp_refuses_a_seed_that_is_not_an_integer(seed):
    # found by test_solve_tsp_raises_only_dicpp_errors (D = zeros((5, 5)), seed = 0.0)
    D = np.zeros((5, 5))
    with pytest.raises(DicppError, match="seed: expected an integer"):
        solve_tsp(D, seed=seed)
