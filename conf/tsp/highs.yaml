# licence-free exact branch and cut on HiGHS (best tour and bound at its work limits)
method: highs
