"""Policy files: Q, per-state temperatures, update counts and JSON metadata in one ``.npz``.

Never pickle: arrays are plain numeric, the metadata is a JSON string stored as a unicode
array, and loading uses ``allow_pickle=False``. Writes are atomic. A truncated, foreign or
inconsistent file raises PolicyFileError with one readable line.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ucql.actions import N_ACTIONS
from ucql.errors import PolicyFileError
from ucql.fileio import atomic_open
from ucql.states import N_STATES

__all__ = ["FORMAT", "FORMAT_VERSION", "PolicyFile", "load_policy", "save_policy"]

FORMAT = "ucql-policy"
FORMAT_VERSION = 1


@dataclass
class PolicyFile:
    q: np.ndarray
    temperatures: np.ndarray
    update_counts: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)


def save_policy(
    path: str | Path,
    q: np.ndarray,
    temperatures: np.ndarray | None = None,
    update_counts: np.ndarray | None = None,
    metadata: dict[str, Any] | None = None,
) -> None:
    """Write a policy atomically. ``metadata`` must be JSON-serialisable (parameters, seed, ...)."""
    from ucql import __version__

    q = np.asarray(q, dtype=np.float64)
    if q.shape != (N_STATES, N_ACTIONS):
        raise PolicyFileError(f"Q must have shape ({N_STATES}, {N_ACTIONS}), got {q.shape}")
    temps = np.ones(N_STATES) if temperatures is None else np.asarray(temperatures, np.float64)
    counts = (
        np.zeros(N_STATES, np.int64)
        if update_counts is None
        else np.asarray(update_counts, np.int64)
    )
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "ucql_version": __version__,
        **(metadata or {}),
    }
    meta_json = json.dumps(meta, sort_keys=True, default=_json_default)
    with atomic_open(path, "wb") as fh:
        np.savez(
            fh, q=q, temperatures=temps, update_counts=counts, metadata_json=np.array(meta_json)
        )


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"metadata value of type {type(obj).__name__} is not JSON-serialisable")


def load_policy(path: str | Path) -> PolicyFile:
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"{path}: policy file not found")
    try:
        with np.load(path, allow_pickle=False) as npz:
            names = set(npz.files)
            missing = {"q", "temperatures", "update_counts", "metadata_json"} - names
            if missing:
                raise PolicyFileError(
                    f"{path}: not a UCQL policy file (missing {', '.join(sorted(missing))})"
                )
            q = np.array(npz["q"])
            temps = np.array(npz["temperatures"])
            counts = np.array(npz["update_counts"])
            meta_json = str(npz["metadata_json"])
    except PolicyFileError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, ValueError, KeyError) as exc:
        raise PolicyFileError(
            f"{path}: unreadable policy file ({type(exc).__name__}: {exc})"
        ) from None
    try:
        meta = json.loads(meta_json)
    except json.JSONDecodeError:
        raise PolicyFileError(f"{path}: metadata is not valid JSON") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise PolicyFileError(f"{path}: not a UCQL policy file (format marker missing)")
    if int(meta.get("format_version", 0)) > FORMAT_VERSION:
        raise PolicyFileError(
            f"{path}: format version {meta['format_version']} is newer than "
            f"this program reads ({FORMAT_VERSION})"
        )
    if q.shape != (N_STATES, N_ACTIONS) or q.dtype.kind != "f":
        raise PolicyFileError(
            f"{path}: Q has shape {q.shape} / dtype {q.dtype}, expected "
            f"({N_STATES}, {N_ACTIONS}) floats"
        )
    if temps.shape != (N_STATES,) or counts.shape != (N_STATES,):
        raise PolicyFileError(f"{path}: temperatures/update_counts must have {N_STATES} entries")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(temps)) and np.all(temps > 0)):
        raise PolicyFileError(
            f"{path}: Q or temperatures contain non-finite or non-positive values"
        )
    if np.any(counts < 0):
        raise PolicyFileError(f"{path}: negative update counts")
    return PolicyFile(q.astype(np.float64), temps.astype(np.float64), counts.astype(np.int64), meta)
