# A world file with a negative size, for the CLI test of world-file errors.
world: { name: bad }
obstacles:
  - { kind: box, x_mm: 1500, length_mm: 300, width_mm: 300, height_mm: -5 }
