# Fields belong to their behaviour's kind.
size: [10, 10]
places:
  - {name: cafe, at: [5, 5]}
people:
  - name: alice
    start: cafe
    behaviour: {kind: wander, place: cafe, area: [[1, 1], [4, 4]]}
  - name: bob
    start: cafe
    behaviour: {kind: waypoints}
  - name: carol
    start: cafe
    behaviour: {kind: waypoints, points: []}
  - name: dan
    start: cafe
    behaviour: {kind: go_to}
  - name: erin
    behaviour: {kind: meeting, facing: robot, distance: 0}
  - name: frank
    start: cafe
    behaviour: {kind: wander, area: [[2, 2], [2, 8]]}
  - name: gina
    start: cafe
    behaviour: {kind: wander, area: [[-1, 2], [5, 20]]}
