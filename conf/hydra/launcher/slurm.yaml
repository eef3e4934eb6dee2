# SLURM through submitit: python run.py -m campaign=thesis hydra/launcher=slurm \
#     hydra.launcher.partition=<partition>
# One array task per job; each task plans one (env, fov, method) configuration.
defaults:
  - submitit_slurm

timeout_min: 120          # the slowest thesis job (tsp_union at 60 deg) takes minutes
cpus_per_task: 2          # numba's Theta* and sensing kernels use every CPU they get
mem_gb: 8
tasks_per_node: 1
nodes: 1
array_parallelism: 24     # the whole thesis sweep at once
partition: null
# one name for the array (Hydra's default, hydra.job.name, is the name of one job)
name: dicpp-${campaign.name}
setup:
  - export NUMBA_NUM_THREADS=${hydra.launcher.cpus_per_task}
