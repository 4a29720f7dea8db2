# The robot and people must fit in the map with their radius, clear of solids.
size: [20, 10]
walls:
  - points: [[10, 0], [10, 6]]
obstacles:
  - {name: kiosk, box: {center: [15, 5], size: [2, 2]}}
places:
  - {name: corner, at: [0.1, 0.1]}
robot:
  start: {at: [15.2, 6.2]}
  radius: 0.3
people:
  - name: alice
    start: {at: [10.3, 3]}
  - name: bob
    start: corner
  - name: carol
    start: {at: [19.9, 5]}
    radius: 0.2
  - name: dan
    start: {at: [10.5, 3]}
