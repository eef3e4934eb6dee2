"""The `make bench` suite: dicpp side by side with the literal procedure and other solvers.

``python -m benchmarks`` (`benchmarks.__main__`) runs the four sections and writes
``results/bench/README.md`` and ``bench.json``; ``python -m benchmarks --quick --out DIR``
runs every section on tiny inputs in seconds (the test suite does). The sections'
modules:

- `benchmarks.literal`: the thesis's procedure taken literally against `plan_configuration`;
- `benchmarks.solvers` and `benchmarks.instances`: dicpp's TSP against OR-Tools and LKH
  on the campaign's union instances and on TSPLIB (vendored in ``benchmarks/data/tsplib``);
- `benchmarks.grid`: Theta* against scipy's Dijkstra, the sensing kernel against its
  reference;
- `benchmarks.report`: the Markdown report from the figures.

Beside the suite, on their own: ``python -m benchmarks.tsp`` (`make bench-tsp`: the TSP
engines on random and grid instances, ``results/bench/tsp.md``),
``python -m benchmarks.foundations`` and ``python -m benchmarks.thetastar`` (the kernels
against their time bars, printed). Nothing here is imported by dicpp.
"""
