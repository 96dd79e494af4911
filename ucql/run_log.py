"""What ``ucql run`` writes as it goes: JSON lines that survive a crash, one file per kind.

Why JSON lines flushed line by line: a run on a real robot can end at any moment (power, a
kill, a fault this code did not foresee); every line written before that is complete on disk
and readable, and ``fsync`` at checkpoints bounds what an OS crash can take. Files in the run
folder: ``events.jsonl`` (what happened: faults, reconnects, playback end, run start/end),
``ticks.jsonl`` (state per tick), ``actions.jsonl`` (action starts and ends with rewards).
"""

from __future__ import annotations

import json
import logging
import os
import time
from pathlib import Path
from typing import IO, Any

from ucql.actions import Action
from ucql.runtime import ActionRecord, Percept
from ucql.states import state_label

__all__ = ["RunLog", "read_jsonl"]

log = logging.getLogger("ucql.run")


class RunLog:
    """A ``ucql.runtime.Recorder`` writing the run folder; ``event(msg)`` stamps the run time."""

    def __init__(self, out_dir: str | Path, *, ticks: bool = True) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._files: dict[str, IO[str]] = {}
        names = ["events", "actions"] + (["ticks"] if ticks else [])
        for name in names:
            self._files[name] = open(  # noqa: SIM115 - kept open for the run, closed in close()
                self.out_dir / f"{name}.jsonl", "a", encoding="utf-8", buffering=1
            )
        self.now = 0.0  # the run time the session last ticked at (for events from devices)
        self._last_message: str | None = None
        self._repeats = 0
        self._last_repeat_t = 0.0
        self.counts = {name: 0 for name in names}

    def _write(self, name: str, record: dict[str, Any]) -> None:
        fh = self._files.get(name)
        if fh is None:
            return
        fh.write(json.dumps(record, separators=(",", ":")) + "\n")  # line-buffered: flushed
        self.counts[name] += 1

    # -------------------------------------------------------------- Recorder protocol

    def on_tick(self, t: float, percept: Percept, state: int) -> None:
        self._write(
            "ticks",
            {
                "t": round(t, 4),
                "s": state,
                "state": state_label(state),
                "target": percept.target_id,
                "reason": percept.reason,
            },
        )

    def on_action_start(
        self, t: float, action: Action, state: int, target_id: int | None, executed: bool
    ) -> None:
        self._write(
            "actions",
            {
                "event": "start",
                "t": round(t, 4),
                "action": Action(action).symbol,
                "s": state,
                "target": target_id,
                "executed": executed,
            },
        )

    def on_action_end(self, record: ActionRecord) -> None:
        reward = None
        if record.reward is not None:
            r = record.reward
            reward = {
                "total": r.total,
                "intrinsic": r.intrinsic,
                "discomfort": r.discomfort,
                "goal": r.goal,
            }
        self._write(
            "actions",
            {
                "event": "end",
                "t_start": round(record.t_start, 4),
                "t": round(record.t_end, 4),
                "action": record.action.symbol,
                "s_start": record.s_start,
                "s_end": record.s_end,
                "target": record.target_id,
                "reward": reward,
                "executed": record.executed,
                "interrupted": record.interrupted,
            },
        )

    def on_event(self, t: float, message: str) -> None:
        """Log an event; the same message again and again (a skipped tick per tick while the
        camera is down) is written once, then summarised when something else happens."""
        if message == self._last_message:
            self._repeats += 1
            self._last_repeat_t = t
            return
        self._flush_repeats()
        self._last_message = message
        log.info("t=%.2f %s", t, message)
        self._write("events", {"t": round(t, 4), "wall": time.time(), "message": message})

    def _flush_repeats(self) -> None:
        if self._repeats:
            text = f"(the previous event repeated {self._repeats} more times)"
            log.info("t=%.2f %s", self._last_repeat_t, text)
            self._write(
                "events", {"t": round(self._last_repeat_t, 4), "wall": time.time(), "message": text}
            )
        self._repeats = 0

    # -------------------------------------------------------------- helpers

    def event(self, message: str) -> None:
        """An event from a device, stamped with the session's current run time."""
        self.on_event(self.now, message)

    def sync(self) -> None:
        """fsync every file (at checkpoints): what is written survives an OS crash too."""
        self._flush_repeats()
        self._last_message = None
        for fh in self._files.values():
            fh.flush()
            os.fsync(fh.fileno())

    def close(self) -> None:
        self._flush_repeats()
        for fh in self._files.values():
            if not fh.closed:
                fh.flush()
                fh.close()


def read_jsonl(path: str | Path) -> list[dict[str, Any]]:
    """Every complete line of a JSON-lines file (a torn last line is skipped, not fatal)."""
    out = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return out
