# @package _global_
# The thesis campaign (section 5.3): python run.py -m campaign=thesis
# Environments A, B, C x FOV 60, 85 deg x Merge 1, Merge 2, TSP over the union and the
# whole-map baseline: 24 jobs. `merge` varies slowest, so jobs running side by side
# plan different (env, fov) and the later methods find the zone tours in the cache.
# Numeric option names are quoted: Hydra reads a bare 60 as a number, not a choice.
campaign:
  name: thesis

hydra:
  sweeper:
    params:
      merge: "'1','2',tsp_union,whole_map"
      env: A,B,C
      fov: "'60','85'"
