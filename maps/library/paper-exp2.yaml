# paper-exp2: a 50 × 50 m indoor floor plan drawn by hand as geometry (metres, origin lower left).
# Walls are 0.6 m thick and centred in one cell column or row, so by the paper's rule (Fig. 3:
# a cell touched by an obstacle is an obstacle) each wall marks exactly one line of cells.
# Doors are cut with `clear: true`. Furniture: desks, shelves, round pillars and tables.
name: paper-exp2
description: >
  50 × 50 m indoor layout at 1 m per cell for Experiment 2 (paper §4.2, Fig. 14-15, Table 3).
  The paper does not publish its maps; this floor plan is ours, drawn by hand as geometry (walls,
  doors, desks, shelves, pillars) in the spirit of Fig. 14-15, with the five start/goal groups
  of Table 3. It was not tuned to reproduce the paper's numbers.
width: 50
height: 50
resolution: 1.0
obstacles:
  # South wing: a wall along y = 22 with four rooms below it.
  - {type: rectangle, min: [0, 22.2], max: [50, 22.8]}
  - {type: rectangle, min: [11.2, 0], max: [11.8, 22.8]}
  - {type: rectangle, min: [24.2, 0], max: [24.8, 22.8]}
  - {type: rectangle, min: [37.2, 0], max: [37.8, 22.8]}
  # North wing: a wall along y = 28 with four rooms above it.
  - {type: rectangle, min: [0, 28.2], max: [50, 28.8]}
  - {type: rectangle, min: [13.2, 28.2], max: [13.8, 50]}
  - {type: rectangle, min: [29.2, 28.2], max: [29.8, 50]}
  - {type: rectangle, min: [40.2, 28.2], max: [40.8, 50]}
  # Doors from the rooms to the corridor (y 23-27) and between neighbouring rooms.
  - {type: rectangle, min: [5.2, 22.2], max: [7.8, 22.8], clear: true}
  - {type: rectangle, min: [16.2, 22.2], max: [18.8, 22.8], clear: true}
  - {type: rectangle, min: [31.2, 22.2], max: [32.8, 22.8], clear: true}
  - {type: rectangle, min: [43.2, 22.2], max: [45.8, 22.8], clear: true}
  - {type: rectangle, min: [3.2, 28.2], max: [5.8, 28.8], clear: true}
  - {type: rectangle, min: [20.2, 28.2], max: [22.8, 28.8], clear: true}
  - {type: rectangle, min: [34.2, 28.2], max: [35.8, 28.8], clear: true}
  - {type: rectangle, min: [45.2, 28.2], max: [46.8, 28.8], clear: true}
  - {type: rectangle, min: [11.2, 4.2], max: [11.8, 6.8], clear: true}
  - {type: rectangle, min: [37.2, 9.2], max: [37.8, 10.8], clear: true}
  - {type: rectangle, min: [29.2, 42.2], max: [29.8, 44.8], clear: true}
  # Desks and shelves (south-west office, lab, store, workshop).
  - {type: rectangle, min: [2.2, 8.2], max: [8.8, 9.8]}
  - {type: rectangle, min: [2.2, 14.2], max: [8.8, 15.8]}
  - {type: rectangle, min: [14.2, 5.2], max: [15.8, 16.8]}
  - {type: rectangle, min: [19.2, 3.2], max: [21.8, 12.8]}
  - {type: rectangle, min: [27.2, 6.2], max: [34.8, 7.8]}
  - {type: rectangle, min: [27.2, 13.2], max: [34.8, 14.8]}
  - {type: rectangle, min: [41.2, 4.2], max: [42.8, 18.8]}
  - {type: rectangle, min: [45.2, 8.2], max: [48.8, 11.8]}
  # Pillars along the corridor.
  - {type: circle, center: [10, 25], radius: 0.7}
  - {type: circle, center: [25, 25], radius: 0.7}
  - {type: circle, center: [40, 25], radius: 0.7}
  # North rooms: a meeting table, shelving, a server room's racks, an L-shaped counter.
  - {type: circle, center: [6.5, 38.5], radius: 2.2}
  - {type: rectangle, min: [17.2, 33.2], max: [18.8, 46.8]}
  - {type: rectangle, min: [22.2, 36.2], max: [26.8, 37.8]}
  - {type: rectangle, min: [32.2, 32.2], max: [33.8, 39.8]}
  - {type: rectangle, min: [36.2, 32.2], max: [37.8, 39.8]}
  - {type: polygon, points: [[43.2, 33.2], [48.8, 33.2], [48.8, 34.8], [44.8, 34.8], [44.8, 40.8], [43.2, 40.8]]}
pairs:
  - {name: group1, start: [2, 2], goal: [18, 20]}
  - {name: group2, start: [16, 30], goal: [49, 47]}
  - {name: group3, start: [26, 2], goal: [48, 48]}
  - {name: group4, start: [38, 49], goal: [3, 3]}
  - {name: group5, start: [3, 48], goal: [48, 2]}
