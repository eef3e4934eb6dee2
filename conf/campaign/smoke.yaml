# @package _global_
# A tiny sweep for fast end-to-end checks: python run.py -m campaign=smoke
# Environment A at 85 deg, Merge 1 and Merge 2, one height pair (SingleHeight h1 x
# TwoHeights h1): 2 jobs of one row each; Merge 2 finds Merge 1's zone tours in the cache.
campaign:
  name: smoke

heights:
  single: 1
  two: 1

hydra:
  sweeper:
    params:
      merge: "'1','2'"
      env: A
      fov: "'85'"
