# exact (Gurobi up to 63 nodes, else HiGHS) under its work limits, else heuristic + bound
method: auto
time_limit: null   # no clock: every solve stops on counts (dicpp.tsp.TspSettings), so results repeat
