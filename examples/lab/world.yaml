# A robotics lab, 10 × 8 m. The robot stands in the middle facing the workbench, its
# arm of three links sweeping back and forth in front of it. Four people try it out: Tom and Vic walk
# up and touch the arm, Uma and Wen reach for it and pull back at the last moment
# (a feint). A safety skill should stop the arm for a touch and carry on after a feint.
name: lab
size: [10, 8]
seed: 11

walls:
  # The lab, its door in the bottom wall between x = 1 and x = 2.2.
  - points: [[1, 0], [0, 0], [0, 8], [10, 8], [10, 0], [2.2, 0]]
    thickness: 0.15

obstacles:
  - {name: workbench, box: {center: [5, 7.4], size: [4, 0.8]}}
  - {name: shelf, box: {center: [9.6, 4], size: [0.6, 3]}}
  - {name: 3d printer, box: {center: [0.7, 5.5], size: [1, 1]}}
  - {name: cart, circle: {center: [8.2, 1.2], radius: 0.4}}

places:
  - {name: home, at: [5, 4], heading: 90}
  - {name: door, at: [1.6, 0.6], heading: 90}
  - {name: bench, at: [5, 6.5], heading: 90}

robot:
  start: home
  arm:
    # shoulder, elbow, wrist: 0.75 m in all, the shoulder's motor the strongest
    links:
      - {length: 0.3, mass: 1.5, min: -90, max: 90, max_torque: 12}
      - {length: 0.25, mass: 1.0, min: -90, max: 90, max_torque: 8, start: 20}
      - {length: 0.2, mass: 0.5, min: -90, max: 90, max_torque: 4, start: -20}
    sweep: {from: -60, to: 60, period: 6}

people:
  - name: tom
    start: {at: [3, 6], heading: -45}
    says:
      - {at: 3, text: "Let me try the arm"}
    touch: {at: 4, kind: touch, link: 2}
  - name: uma
    start: {at: [7.5, 6], heading: -135}
    says:
      - {at: 11, text: "Watch this"}
    touch: {at: 12, kind: feint}
  - name: vic
    start: door
    appear: 14
    behaviour: {kind: waypoints, points: [[3, 2.5]]}
    touch: {at: 20, kind: touch, link: 1}
  - name: wen
    start: {at: [8, 2.5], heading: 150}
    appear: 20
    touch: {at: 24, kind: feint}
    says:
      - {at: 25, text: "Too fast for me"}

commands:
  - {at: 1, say: "Careful, my arm is moving"}
