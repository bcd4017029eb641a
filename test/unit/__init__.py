"""The unit tests (no ROS master), one room per source room of src/panda_sim."""
