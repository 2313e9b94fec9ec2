# A robot file with a typo, for the CLI test: 'camra' instead of 'camera'.
robot:
  name: typo
camra:
  driver: mock
  width: 640
  height: 480
motors:
  driver: mock
