# Every pair: SingleHeight at each flight level (rows) x TwoHeights (h, K) at each h
# (columns). Select one pair with e.g. heights.single=5 heights.two=4.
# (the schema's defaults: heights.single and heights.two unset, K 1)
{}
