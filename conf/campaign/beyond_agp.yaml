# @package _global_
# Beyond the thesis: the Art Gallery cover reduced (redundant points removed, 2-for-1
# swaps) under Merge 2 and the whole-map baseline. python run.py -m campaign=beyond_agp
# The exact cover is campaign=beyond_agp_exact (make reproduce-exact): its integer
# programmes at 85 deg take minutes each.
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      agp: reduced
      merge: "'2',whole_map"
      env: A,B,C
      fov: "'60','85'"
