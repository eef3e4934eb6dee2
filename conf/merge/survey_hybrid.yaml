# the survey grid at the map's own levels, completed by Art Gallery + TSP over the cells it
# misses and joined by Merge 2 into one full-coverage tour (dicpp.planning.hybrid)
method: survey_hybrid
