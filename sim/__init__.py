"""The MuJoCo lobby testbed: the only package that imports mujoco / dm_control.

Off-screen rendering defaults to EGL (Mesa renders on the CPU where there is no GPU); it must
be chosen before mujoco is first imported, so it is set here, in the package's entry point.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
