# The demo robot: groundeye's built-in default (the program embeds this very file), and the
# file to copy when describing a new robot. Every driver is a mock, so it runs on any PC
# without hardware.
#
# Keys marked "required" must be present; every other key may be left out and then takes
# the default shown here. Unknown keys are errors, so a typo cannot go unnoticed.
# Units are in the key names: _mm millimetres, _deg degrees, _mm_s mm per second.
# Robot frame: x forward, y left, z up, origin at the centre of the base on the floor;
# angles are positive to the left (yaw) and downwards (camera pitch).

robot:
  name: demo                       # required: letters, digits, '_' and '-'
  description: Mock camera, two front sonars, mock IMU and motors; runs without hardware.

base:
  kind: tracked                    # tracked | differential
  track_width_mm: 300              # between the track centre lines
  length_mm: 400                   # overall footprint
  width_mm: 350

camera:
  driver: mock                     # required: mock | sim | v4l2
  device: /dev/video0              # ignored by the mock
  width: 640                       # required: capture resolution (even width)
  height: 480                      # required
  fps: 30
  # calibration: camera.yaml      # a camera file from `groundeye calibrate intrinsics` (or ROS
  #                                # camera_calibration), relative to this file; or inline:
  # intrinsics:                    # leave out until the camera is calibrated
  #   fx: 520.0                    # pixels, at the capture resolution
  #   fy: 520.0
  #   cx: 320.0
  #   cy: 240.0
  #   distortion: [0.0, 0.0, 0.0, 0.0, 0.0]   # plumb_bob k1 k2 p1 p2 k3
  mount:
    height_mm: 300                 # lens above the floor
    pitch_deg: 20                  # below the horizon, down positive
    x_mm: 0                        # ahead of the base centre
    y_mm: 0                        # left of the base centre
    yaw_deg: 0
  exposure:                        # fixed, so the floor keeps its colour (Gittoes & Green I.A)
    auto_exposure: false
    exposure_100us: 100            # 10 ms
    auto_white_balance: false
    white_balance_k: 4600
    gain: -1                       # -1 leaves the device's gain alone

# Two forward sonars in the plane of the camera, as on the HMMR: where their echoes meet the
# floor gives the seed stage a line below which the image is floor.
rangers:
  driver: mock                     # none | mock | sim | hcsr04 | mcu
  sensors:
    - name: front_left
      x_mm: 180
      y_mm: 60
      yaw_deg: 0
      beam_width_deg: 15           # HC-SR04 class sonar
      min_mm: 20
      max_mm: 4500                 # no echo within 4.5 m means free space
    - name: front_right
      x_mm: 180
      y_mm: -60
      yaw_deg: 0
      beam_width_deg: 15
      min_mm: 20
      max_mm: 4500

imu:
  driver: mock                     # none | mock | sim | witmotion | mcu

motors:
  driver: mock                     # required: mock | sim | odrive_can | zlac_modbus | mcu_serial
  limits:
    max_speed_mm_s: 500
    max_accel_mm_s2: 1000
    max_decel_mm_s2: 2000

pipeline:
  working_width: 320               # camera resolution / 1, 2 or 4; default / 2
  working_height: 240
  frame_pool: 8                    # 4 to 64 capture buffers
  ring_capacity: 4                 # power of two, 2 to 1024
  threads:
    capture: { cpu: -1, priority: 0 }   # cpu -1: not pinned; priority 0: normal scheduling
    process: { cpu: -1, priority: 0 }   # priority 1..99: SCHED_FIFO (needs CAP_SYS_NICE)

# The robot-centred occupancy grid the camera and the sonars fill in (issue 5).
grid:
  size_mm: 4000                    # 4 m x 4 m around the robot
  cell_mm: 50                      # must divide size_mm
  occupied_probability: 0.9        # the planner treats a cell as occupied above this
  obstacle_fraction: 0.25          # > 25% obstacle pixels make a seen cell occupied
  trusted_range_mm: 3000           # camera cells farther than this stay unknown
  occlusion_band_mm: 100           # obstacle pixels this far beyond an obstacle's base count

# Semi-autonomous navigation: the operator's stick sets a goal, the planner drives to it.
navigation:
  goal_tolerance_mm: 150           # goal reached within this distance
  replan_hz: 5
  stale_perception_ms: 500         # older perception stops the robot
  joystick_scale_mm: 1500          # HMMR eq. 8 scale s: full stick = goal 1.5 m away
  inflation_margin_mm: 50          # clearance around the footprint
  slip_left: 0.0                   # HMMR eq. 11 initial track slip (0: none)
  slip_right: 0.0
  latency_ms: 100                  # capture-to-command budget for the speed governor
  joystick:
    driver: none                   # none | mock | linux
    device: /dev/input/js0         # linux: the joystick device
