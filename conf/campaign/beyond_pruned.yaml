# @package _global_
# Beyond the thesis: every method's search over the height pairs pruned by certified lower
# bounds (thesis chapter 6); the best tour must be the exhaustive search's (the thesis
# campaign). python run.py -m campaign=beyond_pruned
campaign:
  name: beyond

heights:
  prune: true

hydra:
  sweeper:
    params:
      merge: "'1','2',tsp_union,whole_map"
      env: A,B,C
      fov: "'60','85'"
