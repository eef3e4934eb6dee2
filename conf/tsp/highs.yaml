# licence-free exact branch and cut on HiGHS (best tour and bound at the limit)
method: highs
time_limit: 30.0
