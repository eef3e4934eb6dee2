# the thesis's greedy set cover (the default)
method: greedy
