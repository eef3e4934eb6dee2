# @package _global_
# The thesis campaign over ten seeds (issue 25, docs/evidence.md):
# python run.py -m campaign=seeds
# A, B, C x FOV 60, 85 deg x Merge 1, Merge 2, the TSP over the union and the whole map
# x seed 0..9: 240 jobs. The seed drives the Art Gallery step's tie-break and the TSP
# (dicpp.planning.options.PlanOptions.seed). seed varies slowest: seed 0's jobs are the
# thesis campaign's configurations (the same names and hashes), so they come first and
# read the zone tours and whole-map rows the thesis campaign left in the stage cache
# (its keys hold the map, the angle, the options and the code, not the campaign);
# within a seed, merge varies slowest as in thesis.yaml. Timing: docs/evidence.md.
campaign:
  name: seeds

hydra:
  sweeper:
    params:
      seed: 0,1,2,3,4,5,6,7,8,9
      merge: "'1','2',tsp_union,whole_map"
      env: A,B,C
      fov: "'60','85'"
