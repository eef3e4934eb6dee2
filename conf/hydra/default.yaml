# Hydra's own settings for dicpp: the job's name, where single runs and sweeps write,
# the logging (stderr and the job's run.log) and the default launcher.
defaults:
  - override launcher: joblib_local
  # logs on stderr, results on stdout (hydra/job_logging/dicpp.yaml, hydra_logging/dicpp.yaml)
  - override job_logging: dicpp
  - override hydra_logging: dicpp

job:
  # <job> = dicpp.campaign.config.job_name: {env}-fov{alpha}-{method} and a suffix for
  # each non-default option that names jobs (the schema's field metadata says which);
  # the resolver reads them from this configuration, so the folder and the rows' `job`
  # column agree, and a new option needs no edit here.
  name: ${dicpp_job:}

run:
  dir: ${paths.runs_dir}/${campaign.name}/${hydra.job.name}
sweep:
  dir: ${paths.runs_dir}/${campaign.name}
  subdir: ${hydra.job.name}

# dicpp.cli.hydra_app.Preflight (run.py and the dicpp command): every job's configuration
# is checked before Hydra creates a folder; a job refused later has what Hydra made for it
# taken back; a sweep's failed jobs are reported at its end, one line each (README,
# "Troubleshooting").
callbacks:
  preflight:
    _target_: dicpp.cli.hydra_app.Preflight
