"""Exceptions a user can see. The CLI turns each into one line on stderr and exit code 2."""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "FrameError",
    "HardwareError",
    "PolicyFileError",
    "UcqlError",
]


class UcqlError(Exception):
    """Base class for every error that means "bad input", not "bug"."""


class ConfigError(UcqlError):
    """A configuration or scenario file is malformed: names the file, key path and reason."""

    def __init__(self, reason: str, *, file: str | None = None, key: str | None = None):
        self.reason = reason
        self.file = file
        self.key = key
        where = ": ".join(part for part in (file, key) if part)
        super().__init__(f"{where}: {reason}" if where else reason)


class PolicyFileError(UcqlError):
    """A policy or checkpoint file is missing, truncated, foreign or inconsistent."""


class FrameError(UcqlError):
    """An RGB-D frame has the wrong shape, dtype or contents."""


class HardwareError(UcqlError):
    """A camera or robot is unreachable or answered something we cannot use."""
