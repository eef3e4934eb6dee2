# the thesis's greedy set cover (the default)
method: greedy
node_limit: 10000
