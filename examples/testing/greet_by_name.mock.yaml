# The camera sees Alice, whom the robot knows.
- skill: detect_face
  statuses: [RUNNING, SUCCESS]
  writes: {present: true, known: true, name: Alice, confidence: 0.9, distance: 1.5, bearing: 0.0}
# She asks the time after a second of listening.
- skill: listen
  statuses: [RUNNING, RUNNING, SUCCESS]
  writes: {text: "What time is it?", speaker: {name: Alice}}
- skill: classify_intent
  writes: {label: time, confidence: 0.97}
