# A differential robot on two 6.5" hub motors driven by one ZLAC8015D over Modbus RTU
# (RS-485 USB adapter), with a USB webcam through V4L2 and a WitMotion IMU. No rangers.

robot:
  name: zlac-wheeled
  description: 500 mm differential base on ZLAC8015D hub motors, 1280x720 webcam.

base:
  kind: differential
  track_width_mm: 400
  length_mm: 520
  width_mm: 480

camera:
  driver: v4l2
  device: /dev/video0
  width: 1280
  height: 720
  fps: 10                          # YUYV at 1280x720 over USB 2.0: about 10 fps
  mount:
    height_mm: 450
    pitch_deg: 30
    x_mm: 200
  exposure:
    exposure_100us: 80
    white_balance_k: 4000

imu:
  driver: witmotion
  serial_port: /dev/ttyUSB1
  baud: 115200

motors:
  driver: zlac_modbus
  serial_port: /dev/ttyUSB0
  baud: 115200
  slave_id: 1
  wheel_radius_mm: 82.5            # 6.5" hub wheel
  limits:
    max_speed_mm_s: 800
    max_accel_mm_s2: 800
    max_decel_mm_s2: 2000

pipeline:
  working_width: 320               # 1280x720 decimated by 4
  working_height: 180
