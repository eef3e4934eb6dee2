# The default launcher of -m sweeps: Hydra's joblib launcher with two worker
# processes (this machine has two cores; numba kernels inside a job use them too).
# More workers: hydra.launcher.n_jobs=4. On a cluster: hydra/launcher=slurm.
defaults:
  - joblib

n_jobs: 2
