# Parameters of the recorder node (ros2 run edt_tools recorder): the bag writer `edt transfer`
# uses on machines without rosbag2 (in a ROS installation `ros2 bag record` does the same job).
# The key "/**/recorder" applies under any namespace. bag_path must be set per run (a bag is
# never overwritten): --ros-args -p bag_path:=/path/to/new_bag
/**/recorder:
  ros__parameters:
    bag_path: ""                     # directory of the bag to create; must not exist
    flush_period_s: 0.25             # [s] wall time between flushes to the file (what a kill loses)
    poll_period_s: 0.01              # [s] wall time between takes of the received messages
    record_libration: false          # also record libration (the plant's tether librates)
    record_truth: false              # also record elements_truth (the plant has a navigation sensor)
