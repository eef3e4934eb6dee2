name: C
heights_m: [0, 2, 4, 6, 8, 10]
cell_m: 2
depot: [0, 0]
geo: {lat: 45.499, lon: 9.2435, alt_amsl: 120, yaw_deg: 0}
zones:
- name: west
  type: 2
  rows: [0, 63]
  cols: [0, 56]
- name: east.n.n
  type: 1
  rows: [0, 35]
  cols: [56, 71]
- name: east.n.s
  type: 1
  rows: [35, 60]
  cols: [56, 71]
- name: east.s
  type: 1
  rows: [60, 63]
  cols: [56, 71]
