"""The scenario file: one YAML holding a lobby's layout, places, routes, crowd and (later) the
behaviour, reward, agent and experiment blocks.

Why one frozen dataclass tree: every consumer (crowd, world, behaviour model, CLI) reads the
same validated object, and ``load_scenario`` rejects unknown keys and bad values with the file,
the key path and the reason before anything runs. Construction is cheap (no geometry beyond a
check that route points are not inside furniture), so tests build scenarios in code.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sim.layout import Layout
from sim.routes import Point, RouteItem, blocking_obstacle, layout_obstacles
from ucql.config import from_mapping, load_yaml

__all__ = [
    "SCENARIOS_DIR",
    "AppearanceConfig",
    "AvoidanceConfig",
    "CrowdConfig",
    "FlowConfig",
    "LegConfig",
    "MotionConfig",
    "RenderConfig",
    "Scenario",
    "TruncatedNormal",
    "load_scenario",
    "scenario_path",
]

SCENARIOS_DIR = Path(__file__).resolve().parent.parent / "scenarios"

Rgb = tuple[float, float, float]


@dataclass(frozen=True)
class TruncatedNormal:
    """A normal distribution kept within [low, high] by redrawing (no pile-up at the bounds)."""

    mean: float
    sd: float = 0.0
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        if self.sd < 0:
            raise ValueError(f"sd: must be non-negative, got {self.sd}")
        if self.low is not None and self.high is not None and self.low > self.high:
            raise ValueError(f"low: must not exceed high ({self.high}), got {self.low}")
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        if self.sd == 0 and not lo <= self.mean <= hi:
            raise ValueError(f"mean: must lie within [low, high] when sd is 0, got {self.mean}")

    def sample(self, rng: np.random.Generator) -> float:
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        if self.sd == 0.0:
            return self.mean
        for _ in range(32):
            x = self.mean + self.sd * float(rng.standard_normal())
            if lo <= x <= hi:
                return x
        return min(hi, max(lo, self.mean))


@dataclass(frozen=True)
class LegConfig:
    """A follow-up walk of a trip: after ``wait_s`` at the previous route's end, walk ``route``.

    ``away``: while waiting the person is out of the lobby (in the W.C., seated out of view);
    otherwise they stand where the previous route ended (watching the exhibit).
    """

    route: str
    wait_s: TruncatedNormal = field(default_factory=lambda: TruncatedNormal(0.0))
    away: bool = False

    def __post_init__(self) -> None:
        wait = self.wait_s
        if wait.sd > 0 and (wait.low is None or wait.low < 0):
            raise ValueError("wait_s: needs low >= 0 (a wait cannot be negative)")
        if wait.sd == 0 and wait.mean < 0:
            raise ValueError(f"wait_s: must be non-negative, got {wait.mean}")


@dataclass(frozen=True)
class FlowConfig:
    """Poisson arrivals of people (or groups) who walk ``route`` and then the ``then`` legs."""

    route: str
    rate_per_hour: float
    name: str = ""  # defaults to the route name
    group_size: dict[int, float] = field(default_factory=lambda: {1: 1.0})
    then: tuple[LegConfig, ...] = ()

    def __post_init__(self) -> None:
        if self.rate_per_hour < 0:
            raise ValueError(f"rate_per_hour: must be non-negative, got {self.rate_per_hour}")
        if not self.group_size:
            raise ValueError("group_size: must name at least one size")
        for size, p in self.group_size.items():
            if size < 1 or size > 4:
                raise ValueError(f"group_size: sizes must be 1-4, got {size}")
            if p < 0:
                raise ValueError(f"group_size: probabilities must be non-negative, got {p}")
        if sum(self.group_size.values()) <= 0:
            raise ValueError("group_size: probabilities must not all be zero")
        if not self.name:
            object.__setattr__(self, "name", self.route)


@dataclass(frozen=True)
class AvoidanceConfig:
    """Social-force parameters (Helbing & Molnar 1995, Helbing et al. 2000, with a predictive
    sidestep term) and the hard non-overlap radius."""

    radius: float = 0.25  # body disc (m); discs never overlap, never enter obstacles
    relaxation_s: float = 0.5  # tau of the driving term
    person_strength: float = 2.1  # A (m/s^2) of the exponential person repulsion
    person_range: float = 0.3  # B (m)
    anisotropy: float = 0.35  # lambda: weight of people behind relative to in front
    person_cutoff: float = 3.0  # ignore people farther than this (m)
    anticipation_s: float = 3.0  # look-ahead of the predictive sidestep (s)
    sidestep_strength: float = 1.5  # m/s^2 at an imminent head-on collision
    comfort_margin: float = 0.25  # predicted miss distance beyond 2*radius that still triggers
    passing_side: Literal["right", "left"] = "right"  # which way people dodge when head-on
    obstacle_strength: float = 3.0  # m/s^2 at contact
    obstacle_range: float = 0.15  # m
    max_speed_factor: float = 1.3  # cap on speed relative to the desired speed
    group_spacing: float = 0.7  # lateral distance between group members walking abreast (m)

    def __post_init__(self) -> None:
        for name in (
            "radius",
            "relaxation_s",
            "person_range",
            "person_cutoff",
            "anticipation_s",
            "obstacle_range",
            "max_speed_factor",
            "group_spacing",
        ):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: must be positive, got {getattr(self, name)}")
        for name in ("person_strength", "sidestep_strength", "obstacle_strength", "comfort_margin"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}: must be non-negative, got {getattr(self, name)}")
        if not 0.0 <= self.anisotropy <= 1.0:
            raise ValueError(f"anisotropy: must be within [0, 1], got {self.anisotropy}")
        if self.group_spacing < 2 * self.radius:
            raise ValueError(f"group_spacing: must be at least 2*radius, got {self.group_spacing}")


@dataclass(frozen=True)
class MotionConfig:
    """Turning, head and waypoint-following limits of one walker."""

    turn_rate_deg_s: float = 220.0  # body heading smoothing
    head_yaw_rate_deg_s: float = 240.0
    head_pitch_rate_deg_s: float = 150.0
    neck_yaw_limit_deg: float = 70.0
    neck_pitch_limit_deg: float = 30.0
    rest_head_pitch_deg: float = 5.0  # looking slightly down at the path ahead
    waypoint_radius: float = 0.6  # intermediate waypoints count as passed within this (m)
    arrive_radius: float = 0.12  # a route's end is reached within this (m)
    slow_radius: float = 1.0  # people slow down over this distance before a standing stop
    waypoint_jitter: float = 0.15  # sd of the lateral offset of intermediate waypoints (m)

    def __post_init__(self) -> None:
        for name in (
            "turn_rate_deg_s",
            "head_yaw_rate_deg_s",
            "head_pitch_rate_deg_s",
            "waypoint_radius",
            "arrive_radius",
            "slow_radius",
        ):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: must be positive, got {getattr(self, name)}")
        if not 0 < self.neck_yaw_limit_deg <= 90:
            raise ValueError(
                f"neck_yaw_limit_deg: must be within (0, 90], got {self.neck_yaw_limit_deg}"
            )
        if not 0 < self.neck_pitch_limit_deg <= 60:
            raise ValueError(
                f"neck_pitch_limit_deg: must be within (0, 60], got {self.neck_pitch_limit_deg}"
            )
        if self.waypoint_jitter < 0:
            raise ValueError(f"waypoint_jitter: must be non-negative, got {self.waypoint_jitter}")


def _rgb_palette(*colours: Rgb) -> tuple[Rgb, ...]:
    return tuple(colours)


@dataclass(frozen=True)
class AppearanceConfig:
    """Colour palettes (rgb 0..1) each person draws from at spawn."""

    skin: tuple[Rgb, ...] = _rgb_palette(
        (0.96, 0.80, 0.69),
        (0.89, 0.72, 0.60),
        (0.80, 0.62, 0.48),
        (0.66, 0.48, 0.35),
        (0.48, 0.33, 0.23),
        (0.36, 0.24, 0.17),
    )
    hair: tuple[Rgb, ...] = _rgb_palette(
        (0.06, 0.05, 0.05),
        (0.15, 0.10, 0.06),
        (0.30, 0.20, 0.12),
        (0.55, 0.40, 0.25),
        (0.65, 0.63, 0.60),
    )
    shirt: tuple[Rgb, ...] = _rgb_palette(
        (0.92, 0.92, 0.90),
        (0.15, 0.18, 0.30),
        (0.25, 0.38, 0.62),
        (0.55, 0.12, 0.14),
        (0.20, 0.40, 0.28),
        (0.55, 0.55, 0.58),
        (0.10, 0.10, 0.11),
        (0.80, 0.70, 0.50),
    )
    trousers: tuple[Rgb, ...] = _rgb_palette(
        (0.10, 0.10, 0.12),
        (0.18, 0.18, 0.22),
        (0.14, 0.20, 0.35),
        (0.40, 0.36, 0.30),
        (0.45, 0.45, 0.47),
    )
    shoes: tuple[Rgb, ...] = _rgb_palette(
        (0.05, 0.04, 0.04), (0.25, 0.15, 0.08), (0.85, 0.85, 0.85), (0.20, 0.20, 0.22)
    )

    def __post_init__(self) -> None:
        for name in ("skin", "hair", "shirt", "trousers", "shoes"):
            palette = getattr(self, name)
            if not palette:
                raise ValueError(f"{name}: palette must not be empty")
            for rgb in palette:
                if not all(0.0 <= c <= 1.0 for c in rgb):
                    raise ValueError(f"{name}: colours must be rgb in [0, 1], got {list(rgb)}")


@dataclass(frozen=True)
class CrowdConfig:
    """Who comes through the lobby, how they walk and how they avoid each other."""

    dt: float = 0.1  # crowd tick (s)
    flows: tuple[FlowConfig, ...] = ()
    speed: TruncatedNormal = field(
        default_factory=lambda: TruncatedNormal(1.3, 0.2, 0.9, 1.7)
    )  # desired speed (m/s)
    hesitation_speed_factor: float = 0.5  # desired speed multiplier while hesitating
    group_speed_factor: float = 0.9  # groups walk slower than their slowest member alone
    height: TruncatedNormal = field(
        default_factory=lambda: TruncatedNormal(1.68, 0.08, 1.55, 1.90)
    )  # body height (m)
    max_people: int = 20  # arrivals beyond this wait (the world's puppet pool is finite)
    appearance: AppearanceConfig = field(default_factory=AppearanceConfig)
    avoidance: AvoidanceConfig = field(default_factory=AvoidanceConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)

    def __post_init__(self) -> None:
        if not 0.0 < self.dt <= 0.5:
            raise ValueError(f"dt: must be within (0, 0.5], got {self.dt}")
        if not 0.0 < self.hesitation_speed_factor <= 1.0:
            raise ValueError(
                f"hesitation_speed_factor: must be within (0, 1], got "
                f"{self.hesitation_speed_factor}"
            )
        if not 0.0 < self.group_speed_factor <= 1.0:
            raise ValueError(
                f"group_speed_factor: must be within (0, 1], got {self.group_speed_factor}"
            )
        if self.speed.low is None or self.speed.low <= 0:
            raise ValueError("speed: needs a positive low bound")
        if (
            self.height.low is None
            or self.height.high is None
            or not (self.height.low >= 1.0 and self.height.high <= 2.3)
        ):
            raise ValueError("height: needs low >= 1.0 and high <= 2.3 (m)")
        if self.max_people < 1:
            raise ValueError(f"max_people: must be at least 1, got {self.max_people}")


_RESOLUTION = re.compile(r"^([1-9][0-9]{1,4})x([1-9][0-9]{1,4})$")


@dataclass(frozen=True)
class RenderConfig:
    """Off-screen rendering options of the simulated D435 (sim.camera reads them)."""

    resolution: str = "424x240"
    shadows: bool = False
    multisample: bool = False
    depth_noise: bool = True

    def __post_init__(self) -> None:
        if not _RESOLUTION.match(self.resolution):
            raise ValueError(f"resolution: must look like 424x240, got {self.resolution!r}")

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels."""
        w, h = self.resolution.split("x")
        return int(w), int(h)


@dataclass(frozen=True)
class Scenario:
    """One lobby scenario file."""

    name: str = "unnamed"
    description: str = ""
    layout: Layout = field(default_factory=Layout)
    places: dict[str, Point | tuple[Point, ...]] = field(default_factory=dict)
    routes: dict[str, tuple[RouteItem, ...]] = field(default_factory=dict)
    crowd: CrowdConfig = field(default_factory=CrowdConfig)
    render: RenderConfig = field(default_factory=RenderConfig)
    # Placeholders: later work replaces each with a typed, validated block (behaviour model,
    # reward values, agent parameters, experiment protocol). Until then they pass through.
    behaviour: dict[str, Any] = field(default_factory=dict)
    reward: dict[str, Any] = field(default_factory=dict)
    agent: dict[str, Any] = field(default_factory=dict)
    experiment: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._check_places()
        self._check_routes()
        self._check_flows()

    def _check_places(self) -> None:
        rects = layout_obstacles(self.layout)
        radius = self.crowd.avoidance.radius
        for name, value in self.places.items():
            points = value if value and isinstance(value[0], tuple | list) else (value,)
            for k, point in enumerate(points):
                blocked = blocking_obstacle(rects, point[0], point[1], radius)  # type: ignore[index]
                if blocked:
                    where = f"{name}[{k}]" if points is value else name
                    raise ValueError(
                        f"places: {where}: point {list(point)} is within {radius} m of {blocked}"
                    )

    def _check_routes(self) -> None:
        rects = layout_obstacles(self.layout)
        radius = self.crowd.avoidance.radius
        for name, items in self.routes.items():
            if len(items) < 2:
                raise ValueError(f"routes: {name}: needs at least 2 points, got {len(items)}")
            for k, item in enumerate(items):
                if isinstance(item, str):
                    if item not in self.places:
                        raise ValueError(
                            f"routes: {name}[{k}]: unknown place {item!r} "
                            f"(places: {', '.join(sorted(self.places))})"
                        )
                else:
                    blocked = blocking_obstacle(rects, item[0], item[1], radius)
                    if blocked:
                        raise ValueError(
                            f"routes: {name}[{k}]: point {list(item)} is within "
                            f"{radius} m of {blocked}"
                        )

    def _check_flows(self) -> None:
        known = ", ".join(sorted(self.routes))
        for i, flow in enumerate(self.crowd.flows):
            if flow.route not in self.routes:
                raise ValueError(
                    f"crowd: flows[{i}].route: unknown route {flow.route!r} (routes: {known})"
                )
            for j, leg in enumerate(flow.then):
                if leg.route not in self.routes:
                    raise ValueError(
                        f"crowd: flows[{i}].then[{j}].route: unknown route "
                        f"{leg.route!r} (routes: {known})"
                    )

    def place(self, name: str) -> Point:
        """A single-point place (the first point of a multi-point one)."""
        value = self.places[name]
        if value and isinstance(value[0], tuple | list):
            return tuple(value[0])  # type: ignore[return-value]
        return value  # type: ignore[return-value]


def scenario_path(name: str | Path) -> Path:
    """A bare name like ``paper_lobby`` -> the file in the installed ``scenarios/`` folder;
    anything with a suffix or a directory part is taken as a path as it is."""
    path = Path(name)
    if path.suffix or len(path.parts) > 1:
        return path
    return SCENARIOS_DIR / f"{name}.yaml"


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (a bare name resolves through :func:`scenario_path`).

    Raises ``ucql.errors.ConfigError`` naming the file, the key path and the reason.
    """
    path = scenario_path(path)
    return from_mapping(Scenario, load_yaml(path), file=str(path))
