# dicpp campaign runner: `python run.py env=B fov=85 merge=2`, `python run.py -m ...`.
# The schema (every key and its type) is dicpp.campaign.config.JobConfig, registered by run.py
# as `dicpp_schema`: an unknown key or a wrong type is rejected before any work.
defaults:
  - dicpp_schema
  - env: B
  - fov: "85"
  - merge: "2"
  - heights: all
  - tsp: auto
  - campaign: default
  - override hydra/launcher: joblib_local
  - _self_

seed: 0          # drives every random choice (Art Gallery ties, TSP)
force: false     # true: recompute jobs whose results are up to date
perception: 0.0  # perception cost P per covering point (thesis eq. 3.1)
cache_dir: null  # stage cache; null: $DICPP_CACHE, else results/cache

# <job> = dicpp.campaign.config.job_name: a suffix for each non-default seed, K, P and TSP setting
hydra:
  run:
    dir: results/runs/${campaign.name}/${dicpp_job:${env.name},${fov.alpha_deg},${merge.method},${heights.single},${heights.two},${seed},${heights.K},${perception},${tsp.method},${tsp.time_limit}}
  sweep:
    dir: results/runs/${campaign.name}
    subdir: ${dicpp_job:${env.name},${fov.alpha_deg},${merge.method},${heights.single},${heights.two},${seed},${heights.K},${perception},${tsp.method},${tsp.time_limit}}
