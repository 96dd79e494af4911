"""Clothing colours and height: enough to recognise a person who reappears after an occlusion.

Why: in front of an exhibit the person at the tablet hides a third of the picture, and anyone
walking behind them is out of sight for seconds, far longer than a Kalman track should coast.
Without re-identification each reappearance is a new id (an id switch for MOT scoring, and for
the estimator a stranger who starts again from Not Found). Upper- and lower-body colours and
the body height separate most people in a small lobby; position and time since loss rule out
the rest (nobody crosses the room in a second).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ucql.perception.head import colour_features
from ucql.perception.segmentation import PersonCluster

__all__ = ["Appearance", "describe"]

_BANDS = ((0.52, 0.78), (0.18, 0.45))  # shares of the body height: shirt, trousers


@dataclass(frozen=True)
class Appearance:
    """Mean colour features of the upper and lower body (None where not seen) and height."""

    upper: tuple[float, float, float] | None
    lower: tuple[float, float, float] | None
    height: float | None

    def distance(self, other: Appearance) -> float | None:
        """Colour-feature distance over the bands both saw (None: nothing to compare)."""
        parts = []
        for a, b in ((self.upper, other.upper), (self.lower, other.lower)):
            if a is not None and b is not None:
                parts.append(float(np.linalg.norm(np.subtract(a, b))))
        if not parts:
            return None
        d = max(parts)
        if self.height is not None and other.height is not None:
            d += 0.5 * abs(self.height - other.height)  # 10 cm of height ~ 0.05 of colour
        return d

    def blend(self, new: Appearance, rate: float) -> Appearance:
        def mix(a, b):
            if a is None or b is None:
                return b if a is None else a
            return tuple(float(x + rate * (y - x)) for x, y in zip(a, b, strict=True))

        return Appearance(
            mix(self.upper, new.upper),
            mix(self.lower, new.lower),
            new.height if new.height is not None else self.height,
        )


def describe(
    cluster: PersonCluster,
    rgb: np.ndarray,
    stride: int,
    height: float | None,
    intensity_weight: float,
    max_pixels: int = 300,
) -> Appearance:
    """Colour features of a cluster's shirt and trouser bands (by height above the floor)."""
    body = height if height is not None else max(cluster.top, 1.0)
    out: list[tuple[float, float, float] | None] = []
    for lo, hi in _BANDS:
        sel = np.flatnonzero((cluster.heights >= lo * body) & (cluster.heights <= hi * body))
        if sel.size < 8:
            out.append(None)
            continue
        if sel.size > max_pixels:
            sel = sel[:: -(-sel.size // max_pixels)]
        colours = rgb[cluster.rows[sel] * stride, cluster.cols[sel] * stride]
        f = colour_features(colours, intensity_weight)
        out.append(tuple(float(x) for x in np.median(f, axis=0)))
    return Appearance(out[0], out[1], height)
