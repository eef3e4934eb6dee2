# Merge 2 (thesis Algorithm 6, both roles)
method: merge2
