# one TSP over the union of the zones' covering points (thesis 5.3.5)
method: tsp_union
