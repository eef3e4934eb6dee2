# exact (Gurobi up to 63 nodes, else HiGHS) within the time limit, else heuristic + bound
method: auto
time_limit: 2.0
