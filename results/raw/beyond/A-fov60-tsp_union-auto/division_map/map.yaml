name: A
heights_m: [0, 2, 4, 6, 8, 10]
cell_m: 2
depot: [0, 0]
geo: {lat: 45.499, lon: 9.2435, alt_amsl: 120, yaw_deg: 0}
zones:
- name: north.w
  type: 1
  rows: [0, 22]
  cols: [0, 25]
- name: north.e.w
  type: 2
  rows: [0, 22]
  cols: [25, 60]
- name: north.e.e
  type: 2
  rows: [0, 22]
  cols: [60, 70]
- name: south
  type: 2
  rows: [22, 60]
  cols: [0, 70]
