"""Where the MJCF assets live, independent of the working directory.

The ``assets`` folder sits next to ``sim/`` both in a checkout and in an installed wheel
(``assets`` is packaged as data), so a path relative to this file finds it either way without
importing ``assets`` as a package.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ASSETS_DIR", "asset_path"]

ASSETS_DIR: Path = Path(__file__).resolve().parent.parent / "assets"


def asset_path(*parts: str) -> Path:
    """``asset_path("sota", "sota.xml")`` -> absolute path of ``assets/sota/sota.xml``."""
    return ASSETS_DIR.joinpath(*parts)
