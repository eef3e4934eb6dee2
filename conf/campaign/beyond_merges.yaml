# @package _global_
# Beyond the thesis, on the thesis's maps and FOVs (results in results/runs/beyond):
# the re-optimised merges, the survey grid and the survey grid completed to full coverage
# (survey_hybrid). python run.py -m campaign=beyond_merges
# (make reproduce runs the four beyond_* campaigns after the thesis campaign, whose stage
# cache they share: the zone tours are not computed again).
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      merge: "'1+opt','2+opt',lawnmower,survey_hybrid"
      env: A,B,C
      fov: "'60','85'"
