# Lists left empty, or with nothing after the colon, mean none.
size: [12, 8]
walls:
obstacles: []
places:
people:
commands: []
robot:
