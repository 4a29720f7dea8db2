# A train-station hall, 40 × 25 m: the entrance on the left, stairs up to platforms 1
# and 2 in the top wall, the ticket office, a cafe, toilets in the bottom-right corner,
# and the robot's home in the middle of the hall. Six people: a traveller buying a
# ticket, a lost visitor who asks the robot the way, a commuter off a train, a child
# near the departures board, someone at the cafe, and the ticket clerk.
name: station
size: [40, 25]
seed: 7
clock: "08:15"

walls:
  # The outer wall, with gaps for the entrance (x = 0, y 10–15) and the stairs to the
  # platforms (y = 25, x 10–14 and 26–30).
  - points: [[0, 10], [0, 0], [40, 0], [40, 25], [30, 25]]
    thickness: 0.3
  - points: [[26, 25], [14, 25]]
    thickness: 0.3
  - points: [[10, 25], [0, 25], [0, 15]]
    thickness: 0.3
  # The toilets: a room in the corner, its door 3 m wide on the right.
  - points: [[32, 0], [32, 6], [37, 6]]
    thickness: 0.15

obstacles:
  - {name: ticket counter, box: {center: [6, 20], size: [7, 2.4]}}
  - {name: departures, box: {center: [20, 19], size: [4, 0.4]}}
  - {name: cafe counter, box: {center: [36, 16.5], size: [5, 1]}}
  - {name: bench, box: {center: [20, 3], size: [5, 0.7]}}
  - {circle: {center: [32, 12], radius: 0.5}}     # cafe tables
  - {circle: {center: [35, 11.5], radius: 0.5}}
  - {circle: {center: [14, 8], radius: 0.4}}      # pillars
  - {circle: {center: [26, 8], radius: 0.4}}
  - {circle: {center: [14, 17], radius: 0.4}}
  - {circle: {center: [26, 17], radius: 0.4}}

places:
  - {name: home, at: [20, 7], heading: 90}
  - {name: entrance, at: [2, 12.5], heading: 0}
  - {name: ticket office, at: [6, 17.6], heading: 90}
  - {name: platform 1, at: [12, 23.5], heading: 90, radius: 1.0}
  - {name: platform 2, at: [28, 23.5], heading: 90, radius: 1.0}
  - {name: cafe, at: [36, 15], heading: 90, radius: 0.8}
  - {name: toilets, at: [35.5, 3], radius: 0.8}

robot:
  start: home
  # Looks up a little, so a visitor at arm's length stays in the picture.
  camera: {tilt: 10}
  # A microphone array that hears a child across the hall.
  earshot: 6

people:
  # Buys a ticket, then waits under the departures board and goes up to platform 1.
  - name: anna
    start: entrance
    speed: 1.2
    behaviour: {kind: waypoints, points: [ticket office, [12, 19], platform 1], pause: 5}
    says:
      - {at: 6.5, text: "One ticket to Lyon, please"}
      - {after: 4, text: "Thank you, bye"}
  # Behind the counter all day.
  - name: clerk
    start: {at: [6, 22.4], heading: -90}
    behaviour: {kind: stand, facing: -90}
    says:
      - {at: 8.5, text: "That is 24 euros. Platform 1"}
  # Lost: walks up to the robot, asks the way, thanks it and heads for platform 2.
  - name: ben
    start: entrance
    appear: 1
    speed: 1.4
    behaviour: {kind: waypoints, points: [[17.8, 9.5], [27.5, 12], platform 2], pause: 5}
    says:
      - {when_robot_within: 3.5, text: "Excuse me, where is platform 2?"}
      - {when_robot_says: "platform 2", text: "Thank you!"}
  # Off a train on platform 2, hurrying out through the hall on the phone.
  - name: dev
    start: platform 2
    appear: 6
    leave: 28
    speed: 1.6
    behaviour: {kind: waypoints, points: [[22, 14], [8, 12.5], entrance]}
    says:
      - {at: 12, text: "I'm on my way, ten minutes"}
  # Waits for her train near the departures board, and answers the robot.
  - name: emma
    start: {at: [19, 15]}
    height: 1.2
    radius: 0.25
    speed: 0.9
    behaviour: {kind: wander, area: [[17, 12], [23, 15]], pause: 3}
    says:
      - {when_robot_says: "parents", text: "No, I'm waiting for the train!"}
  # Orders a coffee, then queues at the toilets.
  - name: chloe
    start: cafe
    speed: 1.1
    behaviour: {kind: waypoints, points: [cafe, [38.5, 9], [38.5, 4.5], toilets], pause: 6}
    says:
      - {at: 2, text: "A large coffee, please"}
      - {after: 3, text: "Thanks!"}

commands:
  - {at: 2, say: "Good morning, welcome to the station"}
  - {at: 16, say: "Platform 2 is up the stairs, on the right"}
  - {at: 20, drive: {speed: 0.5}}
  - {at: 26, stop: true}
  - {at: 26.5, say: "Hello there! Are you looking for your parents?"}
