# @package hydra.job_logging
# The job's logging (hydra/default.yaml selects it; `hydra/job_logging=disabled`, `none`
# or `default` replace it whole). The library logs through module loggers under `dicpp`;
# their INFO records (the progress of the long stages, the compile of the kernels) go to
# the console on stderr -- stdout carries only the results (the job's table and paths) --
# and to <job>/run.log, each line naming its job (the workers of a sweep share the
# console). `dicpp -q` / `-v` set the level of the `dicpp` logger (WARNING / DEBUG).
version: 1
formatters:
  simple:
    format: '[%(asctime)s][%(name)s][%(levelname)s] - [${hydra.job.name}] %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: simple
    stream: ext://sys.stderr
  file:
    class: logging.FileHandler
    formatter: simple
    filename: ${hydra.runtime.output_dir}/run.log
root:
  level: INFO
  handlers: [console, file]
loggers:
  dicpp:
    level: INFO
disable_existing_loggers: false
