# exact (Gurobi up to 63 nodes, else HiGHS) under its work limits, else heuristic + bound
method: auto
# tsp.time_limit is unset (the schema's default) for every engine: no clock, every solve
# stops on counts (dicpp.tsp.TspSettings), so results repeat
