# @package _global_
# Beyond the thesis: the Art Gallery cover as an integer programme (agp=exact, HiGHS, or
# Gurobi where its size-limited licence takes the model) under Merge 2 and the whole-map
# baseline. make reproduce-exact runs all of it but A's and C's whole map at 85 deg, whose
# covers HiGHS had not finished after hours (each point sees thousands of cells, and the
# time goes into each node's LP, so the node limit does not bound it).
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      agp: exact
      merge: "'2',whole_map"
      env: A,B,C
      fov: "'60','85'"
