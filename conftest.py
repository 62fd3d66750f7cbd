"""Session-wide test order: the tests that run ROS nodes inside the pytest process go last.

After rclpy has run nodes in a process, a child forked from it without exec (the sweep's
process pool) was seen to die of a segmentation fault in plain Python code: the fork copies
the DDS middleware's state without its threads. Run last, no fork follows them.
"""


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: item.get_closest_marker("ros_in_process") is not None)
