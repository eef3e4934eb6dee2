# the set cover as an integer programme (HiGHS; Gurobi where its licence takes the model):
# the fewest covering points, or the best cover and its bound after agp.node_limit nodes
# (default: dicpp.planning.options.AGP_NODE_LIMIT)
method: exact
