# A typo in a person's field.
name: station
size: [40, 25]
places:
  - {name: entrance, at: [2, 12]}
people:
  - name: alice
    start: entrance
  - name: bob
    start: entrance
  - name: carol
    hieght: 1.6
    start: entrance
