# Place names that do not resolve, in each place a name may stand.
size: [20, 10]
places:
  - {name: cafe, at: [5, 5]}
  - {name: toilets, at: [15, 5]}
robot:
  start: hmoe
people:
  - name: alice
    start: cafee
    behaviour: {kind: waypoints, points: [[2, 2], toilet, cafe]}
  - name: bob
    start: cafe
    behaviour: {kind: go_to, place: platform_9}
  - name: carol
    start: toilets
    behaviour: {kind: stand, facing: cfe}
