"""Head yaw per track: a histogram (Bayes) filter over the head's yaw in the robot frame.

Why a histogram and not a Kalman filter on the angle: the cues are multimodal (a head seen
from straight behind or in front looks the same in width, a face half turned away resembles
one half turned toward) and a histogram carries several hypotheses until the colour pattern
or the walking direction settles them. 72 bins of 5 degrees cost microseconds.

Per frame: predict (diffuse by how fast heads turn, pull toward the walking direction when
the person walks, keep a uniform floor), then multiply in the likelihood of this frame's head
measurement, expressed in the yaw relative to the camera ray (theta = 0: face toward the
camera, + = turned to the person's left, which moves the face to the image's right).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ucql.perception.config import HeadPoseConfig
from ucql.perception.head import NOMINAL_HEIGHT, HeadMeasurement, Material

__all__ = ["HeadYawFilter", "head_likelihood", "material_contrast", "wrap_angle"]

_TAU = 2.0 * math.pi


def wrap_angle(a: float | np.ndarray):
    """Angle(s) to [-pi, pi)."""
    return (
        (np.asarray(a) + math.pi) % _TAU - math.pi
        if isinstance(a, np.ndarray)
        else ((a + math.pi) % _TAU - math.pi)
    )


def material_contrast(a: Material, b: Material, config: HeadPoseConfig) -> float:
    """How surely two colour groups are two materials (face and hair), not one material in
    light and shade: chromaticity differences count fully, brightness only beyond the
    ``shading_ratio`` that shading alone makes across one head."""
    dr = a.feature[0] - b.feature[0]
    db = a.feature[1] - b.feature[1]
    w = config.colour_intensity_weight
    di = max(0.0, abs(a.feature[2] - b.feature[2]) - w * math.log(config.shading_ratio))
    return math.sqrt(dr * dr + db * db + di * di)


@lru_cache(maxsize=8)
def _table_grid(n: int) -> np.ndarray:
    return np.linspace(0.0, math.pi, n)


def head_likelihood(
    m: HeadMeasurement, theta: np.ndarray, scale: float, config: HeadPoseConfig
) -> np.ndarray | None:
    """Likelihood of the measurement for each yaw relative to the camera ray ``theta``.

    None when the head says nothing (too few pixels, face and hair indistinguishable)."""
    c = config
    if m.pixels < c.min_head_pixels:
        return None
    log_l = np.zeros_like(theta)
    used = False
    # Pixel counts set how well the fractions are measured (about 1/sqrt(n), floored).
    noise = math.sqrt(max(1.0, 150.0 / m.pixels))
    if len(m.materials) == 2:
        upper, lower = sorted(m.materials, key=lambda mat: -mat.rise)
        if material_contrast(upper, lower, c) >= c.colour_min_contrast:
            # Hair is the upper material from every side (the crown); the face is the other.
            a = np.abs(theta)
            f_hat = np.interp(a, _table_grid(len(c.face_fraction_table)), c.face_fraction_table)
            d_hat = np.sign(theta) * np.interp(
                a, _table_grid(len(c.face_offset_table)), c.face_offset_table
            )
            r_hat = np.interp(a, _table_grid(len(c.face_rise_table)), c.face_rise_table)
            z2 = (
                np.square((lower.fraction - f_hat) / (c.colour_sigma_fraction * noise))
                + np.square((lower.offset - d_hat) / (c.colour_sigma_offset * noise))
                + np.square((lower.rise - r_hat) / (c.colour_sigma_rise * noise))
            )
            # Robust: a head whose colours mislead (outlier) leaves a flat likelihood.
            log_l += np.log((1.0 - c.colour_outlier) * np.exp(-0.5 * z2) + c.colour_outlier * 0.05)
            used = True
    if m.width_m is not None:
        w_hat = scale * (c.head_width + (c.head_length - c.head_width) * np.abs(np.sin(theta)))
        sw = 0.01 + 1.0 * m.range_m / 211.0
        log_l -= 0.5 * np.square((m.width_m - w_hat) / sw)
        used = True
    if not used:
        return None
    span = c.evidence_zero_range - c.evidence_full_range
    reach = min(1.0, max(0.1, (c.evidence_zero_range - m.range_m) / span))
    log_l *= c.evidence_weight * reach
    log_l -= log_l.max()
    return np.exp(log_l)


@lru_cache(maxsize=64)
def _diffusion(n: int, sigma: float) -> np.ndarray:
    """Circulant matrix of a wrapped normal of ``sigma`` rad on n bins (how heads turn)."""
    step = 2.0 * math.pi / n
    d = wrap_angle(np.arange(n) * step)
    kernel = np.exp(-0.5 * np.square(d / max(sigma, 1e-6)))
    kernel /= kernel.sum()
    idx = (np.arange(n)[:, None] - np.arange(n)[None, :]) % n
    return kernel[idx]


class HeadYawFilter:
    """Posterior over the absolute head yaw (robot frame, rad) of one person."""

    def __init__(self, config: HeadPoseConfig) -> None:
        self.config = config
        n = config.bins
        self.centres = -math.pi + (np.arange(n) + 0.5) * (_TAU / n)
        self.p = np.full(n, 1.0 / n)
        self.evidence = 0  # frames with a usable head measurement

    def predict(self, dt: float, walk_heading: float | None, speed: float) -> None:
        c = self.config
        n = c.bins
        sigma = math.radians(c.turn_rate_sd_deg_s) * max(dt, 0.0)
        if sigma > 0:
            self.p = _diffusion(n, round(sigma, 3)) @ self.p
        if walk_heading is not None and speed > c.walk_prior_speed:
            pull = 1.0 - math.exp(-max(dt, 0.0) / c.walk_prior_tau_s)
            prior = np.exp(c.walk_prior_kappa * np.cos(self.centres - walk_heading))
            self.p = (1.0 - pull) * self.p / self.p.sum() + pull * prior / prior.sum()
        self.p = (1.0 - c.uniform_mix) * self.p / self.p.sum() + c.uniform_mix / n

    def update(self, m: HeadMeasurement, bearing_to_camera: float, height: float | None) -> bool:
        """Fold in one measurement. ``bearing_to_camera``: robot-frame direction from the head
        to the camera (rad). Returns whether the measurement carried information."""
        scale = (height or NOMINAL_HEIGHT) / NOMINAL_HEIGHT
        theta = wrap_angle(self.centres - bearing_to_camera)
        like = head_likelihood(m, theta, scale, self.config)
        if like is None:
            return False
        post = self.p * like
        total = post.sum()
        if not total > 0:
            return False
        self.p = post / total
        self.evidence += 1
        return True

    def estimate(self) -> tuple[float, float]:
        """(yaw, confidence): the circular mean within 30 degrees of the mode, and the
        posterior mass within 22.5 degrees of it less the mass as near its reverse: a face
        and the back of a head are the cues' usual confusion, so a belief split between
        them is no belief."""
        n = self.p.size
        k = int(np.argmax(self.p))
        half = max(1, int(round(math.radians(30.0) / (2 * math.pi / n))))
        offs = np.arange(-half, half + 1)
        w = self.p[(k + offs) % n]
        step = 2 * math.pi / n
        shift = float(w @ offs) / max(float(w.sum()), 1e-12)
        yaw = float(wrap_angle(self.centres[k] + shift * step))
        c_half = max(1, int(round(math.radians(22.5) / step)))
        centre = int(round(k + shift)) % n
        window = np.arange(-c_half, c_half + 1)
        near = float(self.p[(centre + window) % n].sum())
        reverse = float(self.p[(centre + n // 2 + window) % n].sum())
        return yaw, max(0.0, near - reverse)
