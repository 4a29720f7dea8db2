# Places outside the map, inside a wall, inside an obstacle.
size: [20, 10]
walls:
  - points: [[10, 0], [10, 6]]
    thickness: 0.2
obstacles:
  - {name: kiosk, box: {center: [15, 5], size: [2, 2], angle: 45}}
  - {circle: {center: [3, 3], radius: 1}}
robot:
  start: {at: [5, 8]}
places:
  - {name: far, at: [25, 5]}
  - {name: below, at: [5, -1]}
  - {name: in_wall, at: [10.05, 3]}
  - {name: in_kiosk, at: [15.5, 5.5]}
  - {name: in_pillar, at: [3.5, 3]}
  - {name: by_the_wall, at: [10.3, 3]}
