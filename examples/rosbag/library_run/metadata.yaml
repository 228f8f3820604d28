rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 25805000000
  files:
  - duration:
      nanoseconds: 25805000000
    message_count: 139
    path: library_run.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 139
  relative_file_paths:
  - library_run.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1
    topic_metadata:
      name: /map
      offered_qos_profiles: []
      serialization_format: cdr
      type: nav_msgs/msg/OccupancyGrid
      type_description_hash: 
        RIHS01_8d348150c12913a31ee0ec170fbf25089e4745d17035792a1ba94d6f0bc0cfc7
  - message_count: 1
    topic_metadata:
      name: /goal_pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 7
    topic_metadata:
      name: /amcl_pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseWithCovarianceStamped
      type_description_hash: 
        RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e
  - message_count: 130
    topic_metadata:
      name: /semantic_objects
      offered_qos_profiles: []
      serialization_format: cdr
      type: affordnav_msgs/msg/SemanticObjectArray
      type_description_hash: 
        RIHS01_e7d8a3fefd93551c0407f74057684065c1591f0f9752092adc8371816b81c6ec
  version: 9
