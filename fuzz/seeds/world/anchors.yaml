# Anchors and aliases are plain YAML and may be used to share values.
size: [20, 10]
walls:
  - points: &outline [[0, 0], [20, 0], [20, 10], [0, 10]]
    closed: true
places:
  - {name: "Café ☕", at: [5, 5]}
  - {name: home, at: [10, 5], heading: 90}
people:
  - name: Zoë
    start: "Café ☕"
    says:
      - {at: 1, text: &hello "Grüß Gott — hello"}
  - name: 'O''Brien'
    start: {at: [15, 5]}
    says:
      - {at: 2, text: *hello}
