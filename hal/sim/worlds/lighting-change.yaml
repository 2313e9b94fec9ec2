# The light drops to 45% at 2 s and comes back brighter at 4.5 s, under a gradient, with a
# camera whose auto exposure and white balance drift slowly (Gittoes & Green I.A).
world: { name: lighting-change, description: Abrupt light changes with exposure and white-balance drift., seed: 16, duration_s: 6 }
floor: { texture: parquet, colour: [150, 105, 65], colour2: [100, 70, 40], scale_mm: 120, contrast: 0.15 }
obstacles:
  - { kind: wall, x_mm: 4500, y_mm: 0, length_mm: 6000, height_mm: 1800, yaw_deg: 90, colour: [220, 220, 210] }
  - { kind: box, x_mm: 2500, y_mm: 300, length_mm: 400, width_mm: 400, height_mm: 400, colour: [170, 45, 40] }
  - { kind: cylinder, x_mm: 3000, y_mm: -600, radius_mm: 150, height_mm: 600, colour: [40, 140, 60] }
lighting:
  brightness: 1.0
  gradient_y_per_m: 0.08
  changes: [ { at_s: 2.0, brightness: 0.45 }, { at_s: 4.5, brightness: 1.25 } ]
  auto_exposure: true
  exposure_time_constant_s: 1.5
  white_balance_drift: 0.06
  white_balance_period_s: 8
camera: { noise: 3.0, motion_blur: true, exposure_ms: 20 }
path:
  - { left_mm_s: 200, right_mm_s: 200, duration_s: 6 }
