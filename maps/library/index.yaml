# The built-in maps. Each entry: file (a plain name in this folder), description (how it was
# made), optional resolution (metres per cell, default 1), pairs (cells (x, y), origin lower left).
# The paper (Processes 2024, 12(5), 855) does not publish its maps: the paper-* maps are ours.

paper-exp1:
  file: paper-exp1.txt
  description: >
    30 × 30 m map at 1 m per cell for Experiment 1 (paper §4.1, Fig. 12, Table 1). The paper
    does not publish its maps; this one is ours, drawn by hand as 20 rectangular blocks
    (27% obstacles) in the spirit of Fig. 12, with the start near the lower-left corner and the
    goal near the opposite one. It was not tuned to reproduce the paper's numbers.
  pairs:
    - {name: exp1, start: [1, 1], goal: [28, 28]}

paper-exp2:
  # Its description and its five start/goal groups (Table 3) are in the file itself.
  file: paper-exp2.yaml

paper-low:
  file: paper-low.txt
  description: >
    30 × 30 m low-complexity map at 1 m per cell (paper Fig. 17, Table 4). The paper does not
    publish its maps; this one is ours: maps.generate("clutter", 30, 30, complexity="low",
    keep_free=[(1, 1), (28, 28)]) with the first seed from 0 that connects start and goal
    (seed 0; rectangular blocks of 1-4 cells up to 15 % obstacles), frozen to this file by
    maps/build_library.py. It was not tuned to reproduce the paper's numbers.
  pairs:
    - {name: low, start: [1, 1], goal: [28, 28]}

paper-medium:
  file: paper-medium.txt
  description: >
    30 × 30 m medium-complexity map at 1 m per cell (paper Fig. 18, Table 5). The paper does
    not publish its maps; this one is ours: maps.generate("clutter", 30, 30,
    complexity="medium", keep_free=[(1, 1), (28, 28)]) with the first seed from 0 that connects
    start and goal (seed 2; blocks of 1-4 cells up to 25 % obstacles), frozen to this file by
    maps/build_library.py. It was not tuned to reproduce the paper's numbers.
  pairs:
    - {name: medium, start: [1, 1], goal: [28, 28]}

paper-high:
  file: paper-high.txt
  description: >
    30 × 30 m high-complexity map at 1 m per cell (paper Fig. 19, Table 6). The paper does not
    publish its maps; this one is ours: maps.generate("clutter", 30, 30, complexity="high",
    keep_free=[(1, 1), (28, 28)]) with the first seed from 0 that connects start and goal
    (seed 3; blocks of 1-4 cells up to 35 % obstacles), frozen to this file by
    maps/build_library.py. It was not tuned to reproduce the paper's numbers.
  pairs:
    - {name: high, start: [1, 1], goal: [28, 28]}

u-trap:
  file: u-trap.txt
  description: >
    The "U" trap the paper cites (§1, Bian et al.): a 30 × 30 map with a U-shaped wall open
    towards the west; the start is inside the U and the goal straight behind its base, so a
    greedy search runs into the base and must back out. Drawn by hand.
  pairs:
    - {name: trap, start: [14, 14], goal: [27, 14]}

maze:
  file: maze.txt
  description: >
    A 31 × 31 perfect maze with 1-cell corridors: maps.generate("maze", 31, 31,
    corridor_width=1, seed=0), frozen by maps/build_library.py. Corner to corner.
  pairs:
    - {name: corners, start: [0, 0], goal: [30, 30]}

rooms:
  file: rooms.txt
  description: >
    A 39 × 39 grid of 9 × 9 rooms with 1-cell walls and a 2-cell door in every shared wall:
    maps.generate("rooms", 39, 39, room_size=9, door_width=2, seed=0), frozen by
    maps/build_library.py. Corner room to corner room.
  pairs:
    - {name: corners, start: [1, 1], goal: [37, 37]}

narrow-corridor:
  file: narrow-corridor.txt
  description: >
    Two halls joined only by a 1-cell-wide, 12-cell-long corridor through a solid block
    (40 × 21 cells). Drawn by hand. Any inflation (maps.inflate with a radius of at least
    one cell) closes the corridor, and the goal becomes unreachable.
  pairs:
    - {name: through, start: [3, 10], goal: [36, 10]}
