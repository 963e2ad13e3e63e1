"""The Zenoh bus: keys, ROS 2 message codecs, session config, brain and body nodes, launcher."""
