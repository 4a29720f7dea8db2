# The gripper sticks once, then opens.
- skill: open_gripper
  statuses: [FAILURE, SUCCESS]
# The arm never reaches the shelf: RUNNING until the timeout halts it.
- skill: move_to_shelf
  statuses: [RUNNING]
# The scanner reads a code; `writes` is what `-> code` binds.
- skill: read_barcode
  writes: {value: "4006381333931"}
