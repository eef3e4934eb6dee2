# fast_tsp + 2-opt/Or-opt, certified by the Held-Karp bound
method: heuristic
time_limit: null   # no clock: every solve stops on counts (dicpp.tsp.TspSettings), so results repeat
