"""One-off measurements beside the package, each run as a script and writing under results/.

- ``python studies/scale.py``: how one configuration's time and memory grow with the map
  (``results/bench/scale.md``, ``scale.json``);
- ``python studies/revisions.py REV``: two revisions' kernels side by side, and whether
  they compute the same (``results/bench/revisions.md``, ``revisions.json``);
- ``python studies/agp_gap.py``: the greedy Art Gallery cover against the reduced and the
  exact ones (``results/beyond/agp_gap.md``, ``agp_gap.json``; ``make reproduce`` runs it);
- ``python studies/plan_tables.py``: the thesis tables from the code
  (``results/studies/plan_tables.md``);
- ``python studies/tutorial_surface_model.py --out DIR`` (``dicpp tutorial``, whose
  surface model ships in the package) and ``python studies/maps/make_campus.py``: the
  data the tutorial and the campus map (``studies/maps/campus``) are made from.

The folder is a package so that the tests import its functions (``from studies import
scale``); nothing in dicpp imports it.
"""
