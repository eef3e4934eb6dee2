name: A
heights_m: [0, 2, 4, 6, 8, 10]
cell_m: 2
depot: [0, 0]
geo: {lat: 45.499, lon: 9.2435, alt_amsl: 120, yaw_deg: 0}
zones:
- name: west
  type: 1
  rows: [0, 60]
  cols: [0, 1]
- name: east
  type: 2
  rows: [0, 60]
  cols: [1, 70]
