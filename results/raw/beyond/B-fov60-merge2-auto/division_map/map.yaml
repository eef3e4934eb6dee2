name: B
heights_m: [0, 2, 4, 6, 8, 10]
cell_m: 2
depot: [0, 0]
geo: {lat: 45.499, lon: 9.2435, alt_amsl: 120, yaw_deg: 0}
zones:
- name: north.n.w
  type: 1
  rows: [0, 10]
  cols: [0, 50]
- name: north.n.e
  type: 1
  rows: [0, 10]
  cols: [50, 70]
- name: north.s
  type: 2
  rows: [10, 63]
  cols: [0, 70]
- name: south
  type: 1
  rows: [63, 80]
  cols: [0, 70]
