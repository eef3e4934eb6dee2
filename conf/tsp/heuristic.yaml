# fast_tsp + 2-opt/Or-opt, certified by the Held-Karp bound
method: heuristic
