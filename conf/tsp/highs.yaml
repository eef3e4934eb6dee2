# licence-free exact branch and cut on HiGHS (best tour and bound at its work limits)
method: highs
time_limit: null   # no clock: every solve stops on counts (dicpp.tsp.TspSettings), so results repeat
