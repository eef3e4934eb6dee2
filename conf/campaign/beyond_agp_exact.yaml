# @package _global_
# Beyond the thesis: the Art Gallery cover as an integer programme (agp=exact, HiGHS, or
# Gurobi where its size-limited licence takes the model) under Merge 2 and the whole-map
# baseline. Part of make reproduce-exact: at 85 deg a whole-map cover's programme takes
# HiGHS minutes (each point sees thousands of cells), whatever the node limit.
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      agp: exact
      merge: "'2',whole_map"
      env: A,B,C
      fov: "'60','85'"
