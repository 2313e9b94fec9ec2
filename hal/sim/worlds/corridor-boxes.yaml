# A 1.6 m wide corridor with boxes along its sides; the robot drives down the middle.
world: { name: corridor-boxes, description: Corridor with boxes on both sides., seed: 11, duration_s: 6 }
floor: { texture: tiles, colour: [180, 178, 170], colour2: [120, 118, 112], scale_mm: 300, contrast: 0.08 }
obstacles:
  - { kind: wall, name: left-wall, x_mm: 3000, y_mm: 850, length_mm: 9000, height_mm: 2000, colour: [220, 215, 200] }
  - { kind: wall, name: right-wall, x_mm: 3000, y_mm: -850, length_mm: 9000, height_mm: 2000, colour: [220, 215, 200] }
  - { kind: box, x_mm: 1800, y_mm: 550, length_mm: 400, width_mm: 300, height_mm: 350, colour: [150, 90, 40] }
  - { kind: box, x_mm: 2800, y_mm: -520, length_mm: 500, width_mm: 350, height_mm: 500, colour: [60, 60, 150] }
  - { kind: box, x_mm: 4200, y_mm: 480, length_mm: 300, width_mm: 300, height_mm: 250, colour: [40, 140, 60] }
path:
  - { left_mm_s: 300, right_mm_s: 300, duration_s: 6 }
