# YAML's .nan and .inf are numbers to YAML, but not to a world.
size: [10, .inf]
physics_hz: .nan
places:
  - {name: home, at: [.nan, 5], heading: -.inf}
robot:
  max_speed: .inf
people:
  - name: alice
    start: {at: [5, 5], heading: .nan}
    speed: .inf
commands:
  - {at: .inf, drive: {speed: .nan}}
