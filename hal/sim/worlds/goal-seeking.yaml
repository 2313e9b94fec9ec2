# The default room (default.yaml's, object for object, but without the rolling ball: the
# planner has no motion prediction yet, and a ball rolling into the robot's side while it
# crosses the lane counts as a collision) driven by the planner instead of a script
# (issue 8): a goal 4.8 m straight ahead, beyond the tape, the floor-coloured box and the
# blue box. groundeye sim writes the trajectory (the robot's
# true path, its own pose estimate, the last plan) as trajectory.png, like Lin et al.'s
# Fig. 7. The run ends once the robot has stood at the goal for half a second; it has 45 s
# (it reaches the goal in about 40 s: it passes the bin on the wrong side, backs out and
# goes round).
world:
  name: goal-seeking
  description: The default room without the ball; the planner drives to a goal 4.8 m ahead.
  seed: 1
  duration_s: 45

floor:
  texture: parquet
  colour: [160, 112, 70]
  colour2: [110, 75, 45]
  scale_mm: 90
  contrast: 0.18

patches:
  - { kind: tape, x_mm: 1200, y_mm: 0, length_mm: 1400, width_mm: 48, yaw_deg: 90, colour: [28, 28, 30] }
  - { kind: paper, x_mm: 800, y_mm: 350, length_mm: 297, width_mm: 210, yaw_deg: 20 }

obstacles:
  - { kind: wall, name: north, x_mm: 1500, y_mm: 2550, length_mm: 8200, width_mm: 100, height_mm: 1500, colour: [214, 210, 198] }
  - { kind: wall, name: south, x_mm: 1500, y_mm: -2550, length_mm: 8200, width_mm: 100, height_mm: 1500, colour: [214, 210, 198] }
  - { kind: wall, name: east, x_mm: 5550, y_mm: 0, length_mm: 5000, width_mm: 100, height_mm: 1500, yaw_deg: 90, colour: [200, 205, 214] }
  - { kind: wall, name: west, x_mm: -2550, y_mm: 0, length_mm: 5000, width_mm: 100, height_mm: 1500, yaw_deg: 90, colour: [200, 205, 214] }
  - { kind: box, name: red-box, x_mm: 2400, y_mm: -700, length_mm: 400, width_mm: 400, height_mm: 400, colour: [170, 45, 40] }
  - { kind: box, name: blue-box, x_mm: 3600, y_mm: 900, length_mm: 600, width_mm: 300, height_mm: 250, yaw_deg: 30, colour: [40, 70, 160] }
  - { kind: chair, name: chair, x_mm: 2000, y_mm: 1500, yaw_deg: -60, colour: [60, 60, 65] }
  - { kind: cylinder, name: bin, x_mm: 4200, y_mm: -1200, radius_mm: 160, height_mm: 450, colour: [60, 140, 70] }
  - { kind: box, name: floor-coloured-box, x_mm: 3000, y_mm: 200, length_mm: 350, width_mm: 350, height_mm: 300, floor_coloured: true }

lighting:
  brightness: 1.0
  gradient_x_per_m: -0.03

camera:
  noise: 2.0

base:
  slip_left: 0.05
  slip_right: 0.07

robot_start: { x_mm: 0, y_mm: 0, yaw_deg: 0 }

goal: { x_mm: 4800, y_mm: 0 }
