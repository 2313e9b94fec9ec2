# The groundeye MCU node (firmware/) in the simulator: `groundeye sim --config
# host/app/robots/mcu-sim.yaml` runs the unchanged firmware/core node as a virtual MCU in
# lockstep with the simulated world (firmware/virtual/world_mcu.hpp). Its rangers time
# HC-SR04 echoes from the world's ranges, its MPU-6050 registers carry the world's rates and
# accelerations, its PI loops drive the simulated tracks through PWM and count their
# encoders, and the host reaches all three through hal/mcu's McuLink with the real codec:
# the same commands, heartbeats, failsafe and range reports as on the robot.
#
# On the robot the same file drives the real node on motors.serial_port (change
# camera.driver to v4l2): the drivers named mcu / mcu_serial are one serial link.

robot:
  name: mcu-sim
  description: 400 mm tracked base on the groundeye MCU node (virtual in the simulator), 4 sonars.

base:
  kind: tracked
  track_width_mm: 300
  length_mm: 400
  width_mm: 350

camera:
  driver: sim                      # on the robot: v4l2
  width: 640
  height: 480
  fps: 30
  mount:
    height_mm: 300
    pitch_deg: 20

# Timed by the node (at most 6: a RangeReport carries 6), staggered across its 60 ms cycle.
rangers:
  driver: mcu                      # through the MCU link that motors.driver opens
  sensors:
    - { name: front_left, x_mm: 180, y_mm: 60, yaw_deg: 0,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }   # HC-SR04: 2 cm to 4 m
    - { name: front_right, x_mm: 180, y_mm: -60, yaw_deg: 0,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }
    - { name: left, x_mm: 0, y_mm: 175, yaw_deg: 90,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }
    - { name: right, x_mm: 0, y_mm: -175, yaw_deg: -90,
        beam_width_deg: 15, min_mm: 20, max_mm: 4000 }

imu:
  driver: mcu                      # the node's MPU-6050, through the same link

motors:
  driver: mcu_serial               # the node's speed loops; in the simulator the virtual MCU
  serial_port: /dev/ttyACM0        # on the robot: the node's USART (USB-serial adapter)
  baud: 115200
  limits:
    max_speed_mm_s: 500            # the node refuses more than its own max_speed (1000)
    max_accel_mm_s2: 1000
    max_decel_mm_s2: 2000
