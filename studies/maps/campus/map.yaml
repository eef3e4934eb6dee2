name: campus
heights_m:
- 0
- 3
- 6
- 9
cell_m: 2
depot:
- 0
- 0
zones: auto
