# Every field of a world file, most of them away from their defaults.
name: station
size: [40, 25]
seed: 7
clock: "09:00:30"
physics_hz: 100
faces: faces.yaml
walls:
  - points: [[0, 0], [40, 0], [40, 25], [0, 25]]
    closed: true
    thickness: 0.2
  - points: [[10, 0], [10, 8]]
obstacles:
  - {name: ticket_office, box: {center: [5, 20], size: [4, 2], angle: 30}}
  - {circle: {center: [20, 12], radius: 0.4}}
places:
  - {name: home, at: [20, 5], heading: 90}
  - {name: cafe, at: [30, 18], radius: 1.0}
  - {name: entrance, at: [2, 12]}
  - {name: toilets, at: [36, 3]}
robot:
  start: home
  radius: 0.35
  max_speed: 0.8
  max_turn_rate: 90
  max_accel: 0.5
  max_turn_accel: 180
  earshot: 4
  camera: {fov: 70, range: 6, height: 1.1, tilt: 12, pixel_noise: 2, embedding_noise: 0.1, max_face_angle: 50}
  scan: {rays: 361, fov: 180, range: 10, noise: 0.02}
  grid: {cells: 32, resolution: 0.1, noise: 0.02}
  arm: {mount: [0.1, -0.25], length: 0.5, min: -45, max: 60, max_velocity: 45, max_accel: 90, start: 10, mass: 1.5, sweep: {from: -30, to: 30, period: 4}, noise: {angle: 0.2, velocity: 2, torque: 0.1}}
people:
  - name: alice
    height: 1.65
    radius: 0.25
    face_seed: 12
    start: entrance
    appear: 2
    leave: 60
    speed: 1.2
    behaviour: {kind: waypoints, points: [[5, 5], cafe, [8, 2]], repeat: true, pause: 1}
    says:
      - {at: 3, text: "Hello"}
      - {when_robot_within: 2, text: "Hi robot", repeat: true}
      - {when_robot_says: "hello", text: "Where are the toilets?"}
      - {after: 2, text: "Thanks", then: {kind: waypoints, points: [toilets, entrance], leave_at_end: true}}
    touch: {at: 10, kind: feint}
  - name: bob
    start: {at: [25, 20], heading: -90}
    behaviour: {kind: go_to, place: toilets}
  - name: carol
    start: cafe
    behaviour: {kind: stand, facing: 180}
  - name: dan
    start: {at: [15, 15]}
    behaviour: {kind: wander, area: [[12, 12], [18, 18]], pause: 3}
  - name: erin
    behaviour: {kind: crossing_left, distance: 3}
  - name: frank
    start: toilets
    behaviour: {kind: stand, facing: cafe}
commands:
  - {at: 0, drive: {speed: 0.5, turn: 10}}
  - {at: 4, stop: true}
  - {at: 5, arm_to: 45}
  - {at: 6, arm_velocity: 30}
  - {at: 7, arm_sweep: {from: -30, to: 30, period: 4}}
  - {at: 8, say: "Hello, welcome to the station"}
