# A tracked robot on two ODrive axes over CAN (CAN Simple, firmware 0.6), a USB webcam
# through V4L2, a WitMotion IMU on a USB-serial adapter and two HC-SR04 sonars on the host's
# GPIO lines. Bring the CAN interface up first:
#   ip link set can0 up type can bitrate 250000
# `groundeye devices` lists the camera's sizes and rates; `gpioinfo` lists GPIO lines.

robot:
  name: odrive-tracked
  description: 450 mm tracked base, two ODrive axes on can0, 640x480 webcam, 2 sonars.

base:
  kind: tracked
  track_width_mm: 340
  length_mm: 450
  width_mm: 420

camera:
  driver: v4l2
  device: /dev/video0              # better a stable name: /dev/v4l/by-id/usb-...-video-index0
  width: 640
  height: 480
  fps: 30
  mount:
    height_mm: 380
    pitch_deg: 25
    x_mm: 120
  exposure:
    auto_exposure: false
    exposure_100us: 100            # 10 ms
    auto_white_balance: false
    white_balance_k: 4600
    gain: -1

rangers:
  driver: hcsr04
  sensors:
    - { name: front_left, x_mm: 220, y_mm: 90, yaw_deg: 15, max_mm: 4000,
        gpio_chip: gpiochip0, trigger_line: 23, echo_line: 24 }
    - { name: front_right, x_mm: 220, y_mm: -90, yaw_deg: -15, max_mm: 4000,
        gpio_chip: gpiochip0, trigger_line: 25, echo_line: 8 }

imu:
  driver: witmotion
  serial_port: /dev/ttyUSB0
  baud: 9600

motors:
  driver: odrive_can
  can_interface: can0
  left_node_id: 0
  right_node_id: 1
  wheel_radius_mm: 38.2            # track sprocket pitch radius
  gear_ratio: 8.0                  # motor turns per sprocket turn (belt reduction)
  limits:
    max_speed_mm_s: 600
    max_accel_mm_s2: 600           # tracks slip when pushed harder
    max_decel_mm_s2: 1500

pipeline:
  frame_pool: 8
