# Gurobi DFJ; the pip licence stops at 63 nodes, larger solves fall back to the heuristic
method: gurobi
