"""Session-wide checks and test order.

No stale kernel: the compiled physics kernels (.so beside their sources, and the installed ones
the nodes run) must have been built from the .py (and .pxd) there now; otherwise the session
stops before the first test (snake_model/physics/kernel_stamp.py). Edited a kernel? Run
scripts/setup.sh. Without any .so the kernels run as plain Python and there is nothing to check.

The tests that run ROS nodes inside the pytest process go last.

After rclpy has run nodes in a process, a child forked from it without exec (the sweep's
process pool) was seen to die of a segmentation fault in plain Python code: the fork copies
the DDS middleware's state without its threads. Run last, no fork follows them.
"""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent
KERNEL_SRC = ROOT / "ros2_ws/src/snake_model/snake_model/physics"


def _kernel_stamp():
    spec = importlib.util.spec_from_file_location("kernel_stamp", KERNEL_SRC / "kernel_stamp.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stale_kernels() -> list[str]:
    stamp = _kernel_stamp()
    found = stamp.problems(KERNEL_SRC)
    installed = ROOT / "ros2_ws/install/snake_model/lib"
    for folder in sorted(installed.glob("python3*/site-packages/snake_model/physics")):
        found += stamp.problems(folder, sources=KERNEL_SRC)
    return found


def pytest_sessionstart(session):
    found = stale_kernels()
    if found:
        pytest.exit("STALE COMPILED KERNEL: the tests would not run the source you see.\n  "
                    + "\n  ".join(found), returncode=pytest.ExitCode.USAGE_ERROR)


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: item.get_closest_marker("ros_in_process") is not None)
