# greedy, then redundant covering points removed and swaps that save a point
method: reduced
node_limit: 10000
