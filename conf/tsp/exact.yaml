# proven optimality, the thesis's regime: Gurobi where its licence takes the model, else
# HiGHS branch and cut at every size under generous node and round counts (no clock)
method: exact
