"""One run seed -> independent random streams with fixed roles.

Fast and rendered runs derive their streams the same way, so the same seed gives the same
passersby (crowd, behaviour) whether or not anything is rendered, and drawing camera noise never
shifts what the people do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Streams", "streams"]

_ROLES = ("crowd", "behaviour", "agent", "camera", "perception", "spare")


@dataclass(frozen=True)
class Streams:
    crowd: np.random.Generator
    behaviour: np.random.Generator
    agent: np.random.Generator
    camera: np.random.Generator
    perception: np.random.Generator
    spare: np.random.Generator


def streams(seed: int) -> Streams:
    children = np.random.SeedSequence(int(seed)).spawn(len(_ROLES))
    return Streams(*(np.random.default_rng(c) for c in children))
