"""The numpy engine the compiled one replaced (commit BASELINE), unpacked from git into a
temporary folder, so that a benchmark can run it beside this tree's engine in one run."""

import os
import subprocess
import tarfile
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "7933128"  # the last numpy engine


def baseline_tree(tmp: Path) -> dict | None:
    """PYTHONPATH of the baseline engine's packages, unpacked from git; None without git."""
    paths = ["ros2_ws/src/snake_sim/snake_sim", "ros2_ws/src/snake_gait_controller/"
             "snake_gait_controller"]
    try:
        blob = subprocess.run(["git", "-C", str(ROOT), "archive", BASELINE, *paths],
                              capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    with tarfile.open(fileobj=BytesIO(blob)) as tar:
        tar.extractall(tmp, filter="data")
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)  # as before: env.sh did not set it
    env.pop("OPENBLAS_NUM_THREADS", None)
    env["PYTHONPATH"] = os.pathsep.join([str(tmp / "ros2_ws/src/snake_sim"),
                                         str(tmp / "ros2_ws/src/snake_gait_controller"),
                                         env.get("PYTHONPATH", "")])
    return env


