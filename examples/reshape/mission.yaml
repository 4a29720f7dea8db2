world: world.yaml
robots:
  stool: stool.tree
  chair: chair.tree
