# Merge 1, then a deterministic local search (2-opt, Or-opt) on the merged tour
method: merge1_opt
