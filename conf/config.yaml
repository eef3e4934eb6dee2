# dicpp campaign runner: `python run.py env=B fov=85 merge=2`, `python run.py -m ...`.
# The schema (every key and its type) is dicpp.campaign.config.JobConfig, registered by
# dicpp.cli.hydra_app as `dicpp_schema`: an unknown key or a wrong type is rejected before any work.
# Results: ${paths.runs_dir}/<campaign>/<job>/ (hydra/default.yaml names the job).
defaults:
  - dicpp_schema
  - paths: default
  - hydra: default
  - env: B
  - fov: "85"
  - merge: "2"
  - heights: all
  - tsp: local
  - agp: greedy
  - campaign: default
  - _self_

# Every other key (seed, force, perception, ...) has the schema's default: only what
# differs from it is written under conf/.
cache_dir: ${paths.cache_dir}  # stage cache: $DICPP_CACHE when set, else ${paths.results_dir}/cache
