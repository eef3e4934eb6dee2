# @package _global_
# Beyond the thesis: the Art Gallery cover reduced (redundant points removed, swaps) and
# exact (an integer programme), under Merge 2 and the whole-map baseline.
# python run.py -m campaign=beyond_agp
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      agp: reduced,exact
      merge: "'2',whole_map"
      env: A,B,C
      fov: "'60','85'"
