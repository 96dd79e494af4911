"""Pixel rays in the robot frame, from the intrinsics and the camera's mounting pose.

Why precomputed: a point is ``t + z * (R @ ray(u, v))``, so with the rotated rays cached per
(intrinsics, pose, stride) deprojecting a pixel costs three multiply-adds. The cache key is the
pose itself, so a camera on a moving mount still gets correct rays (at the cost of a rebuild).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ucql.devices import CameraIntrinsics

__all__ = ["CameraGeometry", "depth_noise_sd"]


def depth_noise_sd(z: np.ndarray | float, f_px: float, subpixel: float, baseline: float):
    """Intel's stereo depth RMS at range z (m): z^2 * subpixel / (f_px * B)."""
    return np.square(z) * (subpixel / (f_px * baseline))


@dataclass(frozen=True, eq=False)
class CameraGeometry:
    """Rotated rays of a subsampled pixel grid. ``rays[..., k]`` is axis k of the robot frame
    per unit of optical depth; ``origin`` is the camera's position in the robot frame."""

    intrinsics: CameraIntrinsics
    pose: np.ndarray  # robot_from_optical 4x4
    stride: int
    rays: np.ndarray  # (h, w, 3) float32
    origin: np.ndarray  # (3,)

    @classmethod
    def build(cls, intrinsics: CameraIntrinsics, pose: np.ndarray, stride: int) -> CameraGeometry:
        s = int(stride)
        us = np.arange(0, intrinsics.width, s, dtype=np.float64)
        vs = np.arange(0, intrinsics.height, s, dtype=np.float64)
        uu, vv = np.meshgrid(us, vs)
        ray = np.stack(
            [
                (uu - intrinsics.ppx) / intrinsics.fx,
                (vv - intrinsics.ppy) / intrinsics.fy,
                np.ones_like(uu),
            ],
            axis=-1,
        )
        pose = np.array(pose, dtype=np.float64)
        rays = (ray @ pose[:3, :3].T).astype(np.float32)
        return cls(intrinsics, pose.copy(), s, np.ascontiguousarray(rays), pose[:3, 3].copy())

    def matches(self, intrinsics: CameraIntrinsics, pose: np.ndarray, stride: int) -> bool:
        return (
            self.stride == stride
            and self.intrinsics == intrinsics
            and np.array_equal(self.pose, np.asarray(pose))
        )

    def points(self, flat_index: np.ndarray, z: np.ndarray) -> np.ndarray:
        """(n, 3) robot-frame points of the subsampled pixels ``flat_index`` at depths ``z``."""
        r = self.rays.reshape(-1, 3)[flat_index]
        return r * z[:, None] + self.origin.astype(np.float32)

    def full_res_points(self, u: np.ndarray, v: np.ndarray, z: np.ndarray) -> np.ndarray:
        """(n, 3) robot-frame points of full-resolution pixels (u, v) at depths z (m)."""
        intr = self.intrinsics
        cam = np.stack([(u - intr.ppx) / intr.fx * z, (v - intr.ppy) / intr.fy * z, z], axis=-1)
        return cam @ self.pose[:3, :3].T + self.origin

    def project(self, points_robot: np.ndarray) -> np.ndarray:
        """(..., 3) robot-frame points -> (..., 2) full-resolution pixels and (...,) depth."""
        p = np.asarray(points_robot, dtype=np.float64) - self.origin
        cam = p @ self.pose[:3, :3]
        return self.intrinsics.project(cam), cam[..., 2]
