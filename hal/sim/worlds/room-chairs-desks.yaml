# An office: chairs and desks as box compounds (Lin et al. Fig. 8), thin legs with floor
# visible between them, on carpet.
world: { name: room-chairs-desks, description: Office with chairs and desks on carpet., seed: 13, duration_s: 7 }
floor: { texture: carpet, colour: [90, 95, 110], colour2: [60, 62, 75], scale_mm: 10, contrast: 0.35 }
obstacles:
  - { kind: wall, x_mm: 2000, y_mm: 2550, length_mm: 9000, height_mm: 2200, colour: [225, 220, 205] }
  - { kind: wall, x_mm: 2000, y_mm: -2550, length_mm: 9000, height_mm: 2200, colour: [225, 220, 205] }
  - { kind: wall, x_mm: 6000, y_mm: 0, length_mm: 5000, height_mm: 2200, yaw_deg: 90, colour: [205, 210, 220] }
  - { kind: desk, x_mm: 3000, y_mm: 1200, length_mm: 1400, width_mm: 700, height_mm: 750, colour: [150, 110, 70] }
  - { kind: chair, x_mm: 2300, y_mm: 700, yaw_deg: 90, colour: [40, 40, 45] }
  - { kind: desk, x_mm: 3500, y_mm: -1300, length_mm: 1200, width_mm: 700, height_mm: 750, yaw_deg: 10, colour: [200, 200, 195] }
  - { kind: chair, x_mm: 2600, y_mm: -800, yaw_deg: -100, colour: [140, 30, 30] }
  - { kind: chair, x_mm: 4500, y_mm: 200, yaw_deg: 180, colour: [40, 40, 45] }
path:
  - { left_mm_s: 250, right_mm_s: 250, duration_s: 3 }
  - { left_mm_s: -120, right_mm_s: 120, duration_s: 1.5 }
  - { left_mm_s: 120, right_mm_s: -120, duration_s: 2.5 }
