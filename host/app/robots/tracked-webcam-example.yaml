# A real-looking robot: a 50 cm tracked chassis on a Raspberry Pi 4 class host, a 720p USB
# webcam on a mast, four HC-SR04 sonars, an IMU and two hub motors on one controller.
#
# It still uses mock drivers, because no real driver exists yet. The lines marked
# "REAL DRIVER:" are the ones that change when they land; everything else (geometry,
# calibration, limits) already describes the hardware and stays as it is.

robot:
  name: tracked-webcam-example
  description: 500 mm tracked base, 1280x720 webcam at 420 mm, 4 sonars. Mock drivers for now.

base:
  kind: tracked
  track_width_mm: 390
  length_mm: 560
  width_mm: 500

camera:
  driver: mock                     # REAL DRIVER: v4l2
  device: /dev/video0              # REAL DRIVER: better a stable name, /dev/v4l/by-id/usb-...
  width: 1280
  height: 720
  fps: 30
  intrinsics:                      # from a checkerboard calibration at 1280x720
    fx: 925.4
    fy: 927.1
    cx: 641.8
    cy: 357.2
    distortion: [0.092, -0.204, 0.0011, -0.0007, 0.081]   # plumb_bob k1 k2 p1 p2 k3
  mount:
    height_mm: 420                 # on a mast above the front of the hull
    pitch_deg: 28
    x_mm: 150
    y_mm: 0
    yaw_deg: 0
  exposure:
    auto_exposure: false
    exposure_100us: 80             # 8 ms: short enough for little motion blur indoors
    auto_white_balance: false
    white_balance_k: 4000          # warm indoor light
    gain: 64

rangers:
  driver: mock                     # REAL DRIVER: the MCU link that times the echoes
  sensors:
    - { name: front_left, x_mm: 270, y_mm: 110, yaw_deg: 10,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }
    - { name: front_right, x_mm: 270, y_mm: -110, yaw_deg: -10,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }
    - { name: left, x_mm: 0, y_mm: 250, yaw_deg: 90,      # side sonars: shorter range, fewer
        beam_width_deg: 15, min_mm: 20, max_mm: 2000 }  # echoes off distant walls
    - { name: right, x_mm: 0, y_mm: -250, yaw_deg: -90,
        beam_width_deg: 15, min_mm: 20, max_mm: 2000 }

imu:
  driver: mock                     # REAL DRIVER: the IMU on the MCU link

motors:
  driver: mock                     # REAL DRIVER: odrive_can, zlac_modbus or mcu_serial; that
                                   # driver's own keys (CAN interface, serial port) come with it
  limits:
    max_speed_mm_s: 800
    max_accel_mm_s2: 600           # tracks slip when pushed harder on smooth floors
    max_decel_mm_s2: 1500

pipeline:
  working_width: 320               # 1280x720 decimated by 4
  working_height: 180
  frame_pool: 8
  ring_capacity: 4
  threads:
    capture: { cpu: 2, priority: 50 }   # pinned, SCHED_FIFO: needs CAP_SYS_NICE or rtprio
    process: { cpu: 3, priority: 40 }
