# An odd capture width, for the CLI test.
robot:
  name: bad-width
camera:
  driver: mock
  width: 641
  height: 480
motors:
  driver: mock
