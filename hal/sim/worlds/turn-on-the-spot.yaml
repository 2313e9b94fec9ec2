# A full turn on the spot among obstacles all around (Maier et al.: the robot "turning on
# the spot"): rotation only, with track slip (HMMR eq. 11) so odometry yaw drifts.
world: { name: turn-on-the-spot, description: One full turn on the spot., seed: 15, duration_s: 8 }
floor: { texture: tiles, colour: [200, 195, 185], colour2: [110, 105, 100], scale_mm: 400, contrast: 0.06 }
obstacles:
  - { kind: box, x_mm: 1500, y_mm: 0, length_mm: 400, width_mm: 400, height_mm: 400, colour: [170, 45, 40] }
  - { kind: cylinder, x_mm: 0, y_mm: 1400, radius_mm: 200, height_mm: 700, colour: [40, 140, 60] }
  - { kind: box, x_mm: -1600, y_mm: 300, length_mm: 300, width_mm: 600, height_mm: 300, colour: [50, 60, 160] }
  - { kind: chair, x_mm: 200, y_mm: -1500, yaw_deg: 45, colour: [60, 60, 65] }
  - { kind: wall, x_mm: 0, y_mm: 3000, length_mm: 6000, height_mm: 2000, colour: [215, 215, 210] }
base: { slip_left: 0.12, slip_right: 0.12 }
path:
  - { left_mm_s: -150, right_mm_s: 150, duration_s: 8 }
