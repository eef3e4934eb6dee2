# the default: deterministic local search with its Held-Karp bound (the gap reported,
# whatever it is), an exact proof only up to 63 nodes where it takes milliseconds.
# tsp.time_limit is unset (the schema's default) for every engine: no clock, every solve
# stops on counts (dicpp.tsp.TspSettings), so results repeat
method: local
