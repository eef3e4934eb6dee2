# dicpp campaign runner: `python run.py env=B fov=85 merge=2`, `python run.py -m ...`.
# The schema (every key and its type) is dicpp.campaign.config.JobConfig, registered by run.py
# as `dicpp_schema`: an unknown key or a wrong type is rejected before any work.
# Results: ${paths.runs_dir}/<campaign>/<job>/ (hydra/default.yaml names the job).
defaults:
  - dicpp_schema
  - paths: default
  - hydra: default
  - env: B
  - fov: "85"
  - merge: "2"
  - heights: all
  - tsp: auto
  - agp: greedy
  - campaign: default
  - _self_

seed: 0          # drives every random choice (Art Gallery ties, TSP)
force: false     # true: recompute jobs whose results are up to date
perception: 0.0  # perception cost P per covering point (thesis eq. 3.1)
cache_dir: ${paths.cache_dir}  # stage cache: $DICPP_CACHE when set, else ${paths.results_dir}/cache
