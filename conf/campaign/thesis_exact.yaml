# @package _global_
# The thesis campaign in the thesis's own regime: every TSP solved to proven optimality
# (tsp=exact: Gurobi where its licence takes the model, HiGHS beyond, under generous node
# and round counts), so that finding 3 (dividing is faster than planning the whole map)
# is tested on the thesis's premise. Merge 1, Merge 2 and the whole map are the methods
# finding 3 compares. make reproduce-exact; python run.py -m campaign=thesis_exact
campaign:
  name: thesis_exact

defaults:
  - override /tsp: exact

hydra:
  sweeper:
    params:
      fov: "'85','60'"   # first, so that the quick 85 deg jobs finish before the long ones
      merge: "'1','2',whole_map"
      env: A,B,C
