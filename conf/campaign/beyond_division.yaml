# @package _global_
# Beyond the thesis: the division searched for instead of drawn by hand
# (dicpp.planning.division.search_division with dicpp.campaign.planned.AUTO_SEARCH), for
# Merge 2 and the TSP over the union on the thesis's maps and FOVs; each job stores the
# best division's height combinations as its rows and division.md / division.json /
# division_map/ beside them. python run.py -m campaign=beyond_division
campaign:
  name: beyond

hydra:
  sweeper:
    params:
      merge: "'2',tsp_union"
      env: A,B,C
      fov: "'60','85'"
      env.division: auto
