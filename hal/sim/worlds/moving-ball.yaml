# A ball rolls back and forth across the robot's path (Maier et al. VII.E); the robot
# stops short of its track and watches.
world: { name: moving-ball, description: A rolling ball crossing in front of the robot., seed: 17, duration_s: 6 }
floor: { texture: uniform, colour: [120, 140, 110], contrast: 0.15 }
obstacles:
  - { kind: ball, x_mm: 1500, y_mm: -2000, to_x_mm: 1500, to_y_mm: 2000, radius_mm: 110, speed_mm_s: 1200, colour: [240, 240, 240] }
  - { kind: wall, x_mm: 4000, y_mm: 0, length_mm: 6000, height_mm: 1500, yaw_deg: 90, colour: [200, 200, 205] }
path:
  - { left_mm_s: 200, right_mm_s: 200, duration_s: 2 }
  - { left_mm_s: 0, right_mm_s: 0, duration_s: 4 }
