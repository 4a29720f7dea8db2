# A hall, 26 × 23 m, with the robot at its post in the middle of the west half, facing
# east. Seven people come one after another, thirteen seconds apart, from 9 m away: one
# walks up to the robot, two head for its sides, two come at it and pass it, two cross in
# front of it. The robot's camera reaches 12 m, far enough to read them as they come.
name: corridor greeter
size: [26, 23]
seed: 3

walls:
  - points: [[0, 0], [26, 0], [26, 23], [0, 23]]
    closed: true
    thickness: 0.2

places:
  - {name: post, at: [8, 11.5], heading: 0}
  - {name: left of post, at: [8, 12.8], heading: 0}
  - {name: right of post, at: [8, 10.2], heading: 0}

robot:
  start: post
  # folded across the front, so that people who come close do not brush it
  arm: {start: 90}
  camera: {range: 12}

people:
  - {name: ana, appear: 0, leave: 12, behaviour: {kind: meeting, distance: 9}}
  - {name: ben, appear: 13, leave: 25, behaviour: {kind: crossing_left, distance: 9}}
  - {name: cleo, appear: 26, leave: 38, behaviour: {kind: avoiding_left, distance: 9}}
  - {name: dev, appear: 39, leave: 51, behaviour: {kind: towards_right, distance: 9}}
  - {name: eva, appear: 52, leave: 64, behaviour: {kind: crossing_right, distance: 9}}
  - {name: finn, appear: 65, leave: 77, behaviour: {kind: avoiding_right, distance: 9}}
  - {name: gia, appear: 78, leave: 90, behaviour: {kind: towards_left, distance: 9}}
