# Merge 1 (thesis Algorithm 5)
method: merge1
