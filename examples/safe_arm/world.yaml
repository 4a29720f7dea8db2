# The contact lab of `arbor train contact`: 8 × 8 m, the robot near the bottom wall facing
# into the room, its arm of three links in front of it, a depth camera's noise on the
# grid. Four people come one after another from the side, just out of the depth grid's
# view, and reach for the arm: two touch it, two feint. The tree keeps the arm working and folds it away when a touch is coming.
name: safe arm
size: [8, 8]
seed: 21
walls:
  - points: [[0, 0], [8, 0], [8, 8], [0, 8]]
    closed: true
    thickness: 0.15
places:
  - {name: home, at: [4, 2.5], heading: 90}
robot:
  start: home
  grid: {cells: 64, resolution: 0.05, noise: 0.03}
  arm:
    # shoulder, elbow, wrist: the arm the contact models were trained on
    links:
      - {length: 0.3, mass: 1.5, min: -90, max: 90, max_torque: 12}
      - {length: 0.25, mass: 1.0, min: -90, max: 90, max_torque: 8}
      - {length: 0.2, mass: 0.5, min: -90, max: 90, max_torque: 4}

people:
  - name: ana
    height: 1.68
    start: {at: [1.95, 4.55], heading: -45}
    appear: 0
    leave: 9.5
    touch: {at: 2, kind: touch, link: 2}
  - name: ben
    height: 1.85
    speed: 1.2
    start: {at: [6.05, 4.55], heading: -135}
    appear: 10
    leave: 19.5
    touch: {at: 11.5, kind: feint, link: 1}
  - name: cleo
    height: 1.6
    speed: 0.9
    start: {at: [5.98, 4.62], heading: -133}
    appear: 20
    leave: 29.5
    touch: {at: 21.5, kind: touch, link: 1}
  - name: dev
    height: 1.75
    start: {at: [2.02, 4.62], heading: -47}
    appear: 30
    leave: 39.5
    touch: {at: 31, kind: feint, link: 2}
