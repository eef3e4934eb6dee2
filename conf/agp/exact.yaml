# the set cover as an integer programme (HiGHS; Gurobi where its licence takes the model):
# the fewest covering points, or the best cover and its bound after node_limit nodes
method: exact
node_limit: 10000
