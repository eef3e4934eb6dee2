# greedy, then redundant covering points removed and swaps that save a point
method: reduced
