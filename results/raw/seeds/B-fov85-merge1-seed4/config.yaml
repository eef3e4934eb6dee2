env:
  name: B
  path: null
  geo:
    lat: null
    lon: null
    alt_amsl: null
    yaw_deg: null
  division: manual
fov:
  alpha_deg: 85.0
merge:
  method: merge1
heights:
  single: null
  two: null
  K: 1
  prune: false
tsp:
  method: local
  time_limit: null
agp:
  method: greedy
  node_limit: 10000
campaign:
  name: seeds
seed: 4
force: false
perception: 0.0
cache_dir: results/cache
paths:
  results_dir: results
  runs_dir: results/runs
  cache_dir: results/cache
flight:
  speed_m_s: 5.0
  climb_m_s: 3.0
  descent_m_s: 1.5
  hold_s: 1.0
export: []
regime: auto
scalable:
  zone_cells: null
  n_jobs: -1
  scheduler: null
repeats: 1
