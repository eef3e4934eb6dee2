# Merge 2, then a deterministic local search (2-opt, Or-opt) on the merged tour
method: merge2_opt
