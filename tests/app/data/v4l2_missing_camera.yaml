# A V4L2 camera whose device node does not exist (tests/app/CMakeLists.txt).
robot:
  name: missing-camera
camera:
  driver: v4l2
  device: /nonexistent/video9
  width: 640
  height: 480
motors:
  driver: mock
