# Snake robot gait controller on a full ROS 2 Jazzy install (Ubuntu 24.04, Python 3.12).
# Build from the repo root (the context is the whole repo):
#   docker build -f docker/Dockerfile -t snake-gait .
#   docker run --rm -it snake-gait                 # runs the demo (scripts/demo.sh)
# See docker/README.md. The image uses the system ROS in /opt/ros/jazzy, not .venv:
# SNAKE_USE_SYSTEM_ROS=1 makes scripts/env.sh source /opt/ros/jazzy/setup.bash + the workspace.
FROM ros:jazzy

ENV DEBIAN_FRONTEND=noninteractive \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1 \
    SNAKE_USE_SYSTEM_ROS=1 \
    RMW_IMPLEMENTATION=rmw_fastrtps_cpp

# numpy/scipy/matplotlib come from apt: Jazzy's rosidl Python extensions are built against
# Ubuntu's numpy 1.x and fail to import under a pip numpy 2.x.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      python3-pip python3-venv python3-dev build-essential cmake \
      python3-numpy python3-scipy python3-matplotlib python3-pytest python3-tqdm \
      python3-colcon-common-extensions \
      ros-jazzy-rmw-fastrtps-cpp ros-jazzy-rosbag2-storage-mcap \
 && rm -rf /var/lib/apt/lists/*

# The rest from PyPI, keeping apt's numpy (the constraint stops pip from upgrading it). MuJoCo
# (snake_mujoco, the 3D counterpart) has cp312 manylinux wheels and runs headless.
RUN python3 -c 'import numpy; print(f"numpy=={numpy.__version__}")' > /tmp/constraints.txt \
 && pip3 install --break-system-packages -c /tmp/constraints.txt \
      numpy scipy matplotlib 'Cython==3.3.2' 'osqp==1.1.3' 'rosbags==0.11.9' \
      'pytest-timeout==2.4.0' 'ruff==0.17.7' \
      'mujoco==4.0.0' 'mujoco-core==4.0.0' 'mujoco-studio==4.0.0' 'glfw==2.11.1' \
      'PyOpenGL==4.0.0' 'websockets==17.4' \
 && rm /tmp/constraints.txt

WORKDIR /opt/snake
COPY . /opt/snake
# Drop build outputs a host checkout may have brought along (the compiled kernels too), then
# build the workspace: colcon compiles snake_model's Cython kernels against this Python 3.12;
# the system's tf2_msgs (ros:jazzy has it) replaces the workspace's message-only stand-in.
RUN rm -rf .venv ros2_ws/build ros2_ws/install ros2_ws/log \
 && rm -f ros2_ws/src/*/*/*.so ros2_ws/src/*/*/*.c \
 && . /opt/ros/jazzy/setup.sh \
 && cd ros2_ws \
 && colcon build --base-paths src --event-handlers summary+ --packages-skip tf2_msgs \
      --cmake-args -DBUILD_TESTING=OFF

CMD ["bash", "scripts/demo.sh"]
