"""One meaning per public name: a name two packages export is the same object in both."""

import importlib
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _packages() -> list[str]:
    inits = sorted((ROOT / "dicpp").rglob("__init__.py"))
    return [".".join(p.relative_to(ROOT).parent.parts) for p in inits
            if "__pycache__" not in p.parts]


def test_no_public_name_means_two_things():
    where = defaultdict(list)
    for name in _packages():
        mod = importlib.import_module(name)
        for public in getattr(mod, "__all__", ()):
            where[public].append((name, getattr(mod, public)))
    clashes = [f"{public}: " + ", ".join(f"{pkg}.{public} is {obj!r}" for pkg, obj in found)
               for public, found in sorted(where.items())
               if len({id(obj) for _, obj in found}) > 1]
    assert not clashes, "public names with two meanings:\n" + "\n".join(clashes)


def test_the_map_check_and_the_tour_check_have_their_own_names():
    import dicpp.planning
    import dicpp.world
    from dicpp.geometry import sensing
    from dicpp.world import validate

    assert dicpp.world.validate is validate            # the module, not a function over it
    assert dicpp.world.validate_map is validate.validate_map
    assert dicpp.planning.validate.__module__ == "dicpp.planning.tour"
    assert sensing.roofed_ground_cells is validate.roofed_ground_cells
    assert not hasattr(dicpp.world, "unseen_ground_cells")
