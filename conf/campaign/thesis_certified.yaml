# @package _global_
# The thesis campaign under tsp=certified, the default before issue 23: every TSP proven
# optimal or its tour certified within 1 % of a HiGHS bound. The report lists every grid
# cell in which the default regime (tsp=local) differs from it.
# make reproduce-certified; python run.py -m campaign=thesis_certified
campaign:
  name: thesis_certified

defaults:
  - override /tsp: certified

hydra:
  sweeper:
    params:
      merge: "'1','2',tsp_union,whole_map"
      env: A,B,C
      fov: "'60','85'"
