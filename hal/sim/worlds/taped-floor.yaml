# Dark tape strips and sheets of paper on a plain floor: floor that does not look like
# floor (Gittoes & Green Fig. 1; Lin et al. Fig. 4). Ground truth labels them floor.
world: { name: taped-floor, description: Tape strips and paper sheets on a uniform floor., seed: 12, duration_s: 5 }
floor: { texture: uniform, colour: [150, 140, 120], contrast: 0.1 }
patches:
  - { kind: tape, x_mm: 900, y_mm: 0, length_mm: 1600, width_mm: 48, yaw_deg: 90, colour: [25, 25, 28] }
  - { kind: tape, x_mm: 1700, y_mm: 200, length_mm: 1800, width_mm: 48, yaw_deg: 30, colour: [25, 25, 28] }
  - { kind: tape, x_mm: 2400, y_mm: -300, length_mm: 900, width_mm: 50, yaw_deg: 0, colour: [200, 40, 30] }
  - { kind: paper, x_mm: 1200, y_mm: -400, length_mm: 297, width_mm: 210, yaw_deg: 15 }
  - { kind: paper, x_mm: 2000, y_mm: 500, length_mm: 297, width_mm: 210, yaw_deg: -40 }
obstacles:
  - { kind: wall, x_mm: 4000, y_mm: 0, length_mm: 5000, height_mm: 1500, yaw_deg: 90, colour: [210, 210, 215] }
  - { kind: box, x_mm: 2800, y_mm: 700, length_mm: 400, width_mm: 400, height_mm: 400, colour: [170, 45, 40] }
path:
  - { left_mm_s: 250, right_mm_s: 250, duration_s: 5 }
