# Parquet that turns into grey PVC 2 m ahead (Maier et al. VII.B): both are floor.
world: { name: floor-covering-change, description: Parquet to PVC mid-room., seed: 14, duration_s: 6 }
floor: { texture: parquet, colour: [165, 115, 70], colour2: [110, 75, 45], scale_mm: 90, contrast: 0.2 }
patches:
  - kind: covering
    x_mm: 4000
    y_mm: 0
    length_mm: 4000
    width_mm: 6000
    material: { texture: uniform, colour: [120, 125, 130], contrast: 0.05 }
obstacles:
  - { kind: wall, x_mm: 6100, y_mm: 0, length_mm: 6000, height_mm: 1800, yaw_deg: 90, colour: [215, 215, 210] }
  - { kind: box, x_mm: 3500, y_mm: -600, length_mm: 500, width_mm: 400, height_mm: 450, colour: [50, 90, 160] }
path:
  - { left_mm_s: 300, right_mm_s: 300, duration_s: 6 }
