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
