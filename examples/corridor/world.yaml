# A corridor, 14 × 8 m, with the robot standing in it facing along it (east). Nine
# people come one after another, six seconds apart, each acting out one of the nine
# interaction scenarios of the intention research: crossing in front of the robot to
# its left or right, meeting it, leaving it, passing it on its left or right, heading
# for its left or right side, and standing in front of it. Each is laid out 3 m from
# the robot's start pose and leaves before the next one comes.
name: corridor
size: [14, 8]
seed: 5

walls:
  - points: [[0, 0], [14, 0], [14, 8], [0, 8]]
    closed: true
    thickness: 0.2

places:
  - {name: home, at: [4, 4], heading: 0}
  - {name: far end, at: [12.5, 4], heading: 0}

robot:
  start: home
  # The arm folded across the front of the body, so that people who come close (meeting,
  # leaving from just in front) do not brush against it.
  arm: {start: 90}

people:
  - {name: ada, appear: 0, leave: 5.5, behaviour: {kind: crossing_left, distance: 3}}
  - {name: bo, appear: 6, leave: 11.5, behaviour: {kind: crossing_right, distance: 3}}
  - name: cai
    appear: 12
    leave: 17.5
    behaviour: {kind: meeting, distance: 3}
    says:
      - {when_robot_within: 1.5, text: "Hi! Can you help me?"}
  - {name: dina, appear: 18, leave: 23.5, behaviour: {kind: leaving, distance: 3}}
  - {name: eli, appear: 24, leave: 29.5, behaviour: {kind: avoiding_left, distance: 3}}
  - {name: fay, appear: 30, leave: 35.5, behaviour: {kind: avoiding_right, distance: 3}}
  - {name: gus, appear: 36, leave: 41.5, behaviour: {kind: towards_left, distance: 3}}
  - {name: hana, appear: 42, leave: 47.5, behaviour: {kind: towards_right, distance: 3}}
  - name: ivo
    appear: 48
    leave: 54
    behaviour: {kind: standing, distance: 3}
    says:
      - {at: 49, text: "Hello robot"}
