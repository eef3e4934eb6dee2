# Where a run writes (schema dicpp.campaign.config.PathsConfig). A relative path starts
# at the working directory (the repository under `make`); every folder follows
# results_dir, so paths.results_dir=/scratch/dicpp moves runs and cache at once.
# results_dir: the schema's `results`
runs_dir: ${paths.results_dir}/runs    # <campaign>/<job>/ folders: Hydra's run and sweep dirs
# the stage cache: $DICPP_CACHE when set (a cluster's shared scratch), else in results_dir
cache_dir: ${oc.env:DICPP_CACHE,${paths.results_dir}/cache}
