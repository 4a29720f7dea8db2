# The arm's start, its sweep and a commanded angle beyond its limits.
size: [10, 10]
robot:
  arm: {min: -30, max: 30, start: 50, sweep: {from: -40, to: 20, period: 2}}
commands:
  - {at: 1, arm_to: 90}
  - {at: 2, arm_sweep: {from: 0, to: 35, period: 1}}
