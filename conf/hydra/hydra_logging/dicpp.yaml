# @package hydra.hydra_logging
# Hydra's own log lines (a sweep's "Launching N jobs", each job's overrides): Hydra's
# default, on stderr instead of stdout, so that stdout carries only the results.
# `hydra/hydra_logging=disabled` silences them.
version: 1
formatters:
  simple:
    format: '[%(asctime)s][HYDRA] %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: simple
    stream: ext://sys.stderr
root:
  level: INFO
  handlers: [console]
disable_existing_loggers: false
