# The living room of ../living_room with two contextual robots, a mobile step stool and
# a mobile chair, and a visitor who comes in at the door heading for the coffee table.
# The robots mean to bring her to the work table instead: first by moving slowly near
# her until she is curious and confident, then by leading the way (see README.md).
name: reshape
size: [8, 6]
seed: 21
clock: "19:30"

walls:
  # The room, the door gap between x = 3 and x = 4.2 in the top wall.
  - points: [[3, 6], [0, 6], [0, 0], [8, 0], [8, 6], [4.2, 6]]
    thickness: 0.15

obstacles:
  - {name: sofa, box: {center: [2.5, 0.9], size: [2.2, 0.8]}}
  - {name: coffee table, box: {center: [2.5, 2.7], size: [1.2, 0.6]}}
  - {name: work table, box: {center: [6.5, 4.5], size: [1.6, 0.8]}}
  - {name: bookshelf, box: {center: [0.35, 4.4], size: [0.4, 1.8]}}
  - {name: plant, circle: {center: [7.5, 0.5], radius: 0.25}}

places:
  - {name: home, at: [6.6, 1.2], heading: 150}
  - {name: door, at: [3.6, 5.3], heading: -90}
  - {name: sofa, at: [2.5, 1.85], heading: -90}
  - {name: coffee table, at: [2.5, 3.8], heading: -90}
  - {name: work table, at: [6.5, 3.3], heading: 90}
  - {name: bookshelf, at: [1.15, 4.4], heading: 180}

robots:
  - name: stool
    start: {at: [5.0, 1.2], heading: 120}
    scan: {fov: 360}
  - name: chair
    start: {at: [6.6, 1.5], heading: 150}
    scan: {fov: 360}

reshaping:
  # a stool or a chair is furniture: a curious visitor steps right up to it, into the
  # 30 cm the robots' mood rule reads as confidence
  follow_distance: 0.55

people:
  - name: ada
    start: door
    appear: 1
    speed: 0.9
    behaviour: {kind: reshapable, goal: coffee table}
