"""Test-wide set-up: off-screen rendering through EGL, chosen before anything imports mujoco
(Mesa renders on the CPU where there is no GPU)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
