# Outdoor-like ground (Yu et al. 3.3.1): stones and low rocks, a step, a slope and a ditch
# below ground level, a stone coloured like the ground, open sky beyond 30 m.
world: { name: outdoor-stones, description: "Stones, rocks, a step, a slope and a ditch on rough ground.", seed: 18, duration_s: 6, background: [170, 200, 235] }
floor: { texture: carpet, colour: [120, 105, 80], colour2: [80, 70, 50], scale_mm: 40, contrast: 0.4 }
obstacles:
  - { kind: rock, name: stone, x_mm: 1800, y_mm: 500, radius_mm: 250, height_mm: 300, colour: [130, 130, 125] }
  - { kind: rock, name: low-rock, x_mm: 1400, y_mm: -400, radius_mm: 200, height_mm: 80, colour: [110, 100, 90] }
  - { kind: rock, name: ground-coloured-stone, x_mm: 2600, y_mm: -200, radius_mm: 220, height_mm: 200, floor_coloured: true }
  - { kind: step, x_mm: 3500, y_mm: 900, length_mm: 600, width_mm: 1200, height_mm: 150, colour: [150, 140, 130] }
  - { kind: slope, x_mm: 4200, y_mm: -900, length_mm: 1500, width_mm: 1000, height_mm: 500, colour: [140, 120, 90] }
  - { kind: ditch, x_mm: 3000, y_mm: 0, length_mm: 400, width_mm: 1500, depth_mm: 300 }
lighting: { brightness: 1.15, gradient_x_per_m: -0.04 }
base: { slip_left: 0.1, slip_right: 0.08 }
path:
  - { left_mm_s: 300, right_mm_s: 300, duration_s: 6 }
