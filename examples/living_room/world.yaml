# A living room, 8 × 6 m, with the door in the top wall: a sofa and a coffee table, a
# work table, a bookshelf against the left wall. Each piece of furniture has a place in
# front of it: the goals a person may head for, which a goal-prediction skill guesses
# from how they walk. Mia goes round the room looking for her glasses; Leo gets up from
# the sofa, goes to the work table and the bookshelf, and leaves. The robot rolls out of
# its corner and tells Mia where her glasses are.
name: living_room
size: [8, 6]
seed: 3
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

robot:
  start: home

people:
  # Round and round: bookshelf, work table, coffee table, looking for her glasses.
  - name: mia
    start: door
    speed: 1.0
    behaviour: {kind: waypoints, points: [bookshelf, work table, coffee table], repeat: true, pause: 6}
    says:
      - {at: 9, text: "Where did I put my glasses?"}
      - {when_robot_says: "glasses", text: "Oh, thank you!"}
  # Gets up from the sofa, works a little, takes a book and leaves.
  - name: leo
    start: sofa
    appear: 2
    leave: 28
    speed: 1.1
    behaviour: {kind: waypoints, points: [[4, 1.9], work table, bookshelf, door], pause: 3}
    says:
      - {at: 16, text: "I'll be in the kitchen"}

commands:
  - {at: 8, drive: {speed: 0.3}}
  - {at: 12, stop: true}
  - {at: 13, say: "Mia, your glasses are on the bookshelf"}
