# A line has exactly one trigger, a command exactly one action.
size: [10, 10]
people:
  - name: alice
    start: {at: [5, 5]}
    says:
      - {after: 1, text: "first, after what?"}
      - {text: "never said"}
      - {at: 2, when_robot_within: 1, text: "two triggers"}
      - {when_robot_says: "", text: ""}
commands:
  - {at: 1}
  - {at: 2, drive: {speed: 0.5}, say: "and talk"}
  - {at: 3, stop: false}
  - {at: 4, say: " "}
