# fast_tsp + 2-opt/Or-opt, certified by the Held-Karp bound
method: heuristic
time_limit: 1.0
