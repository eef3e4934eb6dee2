# @package _global_
# Repeated timings (issue 25, docs/evidence.md): python run.py -m campaign=timing
# The thesis campaign's 24 jobs at seed 0, each planned three times cold (repeats=3:
# fresh planning contexts, no stage cache read, dicpp.campaign.job) with the same rows
# checked every time; the rows carry the median seconds of each stage, done.json every
# repeat's (stage_seconds_repeats). The jobs are named ...-rep3, so they never share a
# folder or a resume record with the thesis jobs planned once.
campaign:
  name: timing
repeats: 3

hydra:
  sweeper:
    params:
      merge: "'1','2',tsp_union,whole_map"
      env: A,B,C
      fov: "'60','85'"
