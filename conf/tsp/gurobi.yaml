# Gurobi DFJ; the pip licence stops at 63 nodes, larger solves fall back to the heuristic
method: gurobi
time_limit: null   # no clock: every solve stops on counts (dicpp.tsp.TspSettings), so results repeat
