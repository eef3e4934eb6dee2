# the local search certified within 1 %: Gurobi up to 63 nodes, else HiGHS MIP rounds
# (all of them up to 200 nodes, above it until the bound is within 1 % of the tour);
# the campaign default before issue 23, slower by the certificates' seconds
method: certified
