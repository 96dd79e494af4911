"""Shared pieces of the hardware-path tests: synthetic recordings, the sim-robot server in a
subprocess, a TCP proxy that injects faults, and a tracker stand-in. Real parts throughout:
librealsense writes and plays the recordings, sockets are real TCP on 127.0.0.1."""

from __future__ import annotations

import contextlib
import os
import selectors
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

from ucql.devices import CameraIntrinsics, RGBDFrame

ROOT = Path(__file__).resolve().parent.parent
INTR = CameraIntrinsics(424, 240, fx=211.0, fy=211.0, ppx=212.6, ppy=117.7)


def synthetic_frame(k: int, intr: CameraIntrinsics = INTR, fps: int = 10) -> RGBDFrame:
    """A wall at 3 m with a block that moves one pixel per frame (each frame is different)."""
    depth = np.full((intr.height, intr.width), round(3.0 / intr.depth_scale), dtype=np.uint16)
    depth[:, :8] = 0  # the D435's invalid left band
    x = 40 + k
    depth[80:200, x : x + 40] = round(1.5 / intr.depth_scale)
    rgb = np.zeros((intr.height, intr.width, 3), dtype=np.uint8)
    rgb[..., 0] = (np.arange(intr.width) % 256).astype(np.uint8)
    rgb[..., 1] = k % 256
    rgb[80:200, x : x + 40, 2] = 255
    return RGBDFrame(rgb, depth, intr, timestamp=(k + 1) / fps, frame_number=k + 1)


def write_synthetic_recording(
    path: Path, n: int = 20, fps: int = 10, intr: CameraIntrinsics = INTR
) -> list[RGBDFrame]:
    from ucql.hardware.rs_recording import RealSenseRecordingWriter

    frames = [synthetic_frame(k, intr, fps) for k in range(n)]
    with RealSenseRecordingWriter(path, intr, fps) as writer:
        for f in frames:
            writer.write(f)
    return frames


class EmptyTracker:
    """Sees nobody: for tests about devices and faults, not about perception."""

    def update(self, frame):
        return []


def real_tracker_or_none():
    """``ucql.perception.DepthPeopleTracker()`` when that package is installed, else None."""
    try:
        from ucql.perception import DepthPeopleTracker
    except ImportError:
        return None
    return DepthPeopleTracker()


class SimRobotProcess:
    """``ucql sim-robot`` in a subprocess, so that killing it is a real server death."""

    def __init__(self, port: int = 0) -> None:
        self.port = port
        self.proc: subprocess.Popen | None = None

    def start(self, timeout: float = 30.0) -> SimRobotProcess:
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "ucql.cli", "sim-robot", "--port", str(self.port), "--quiet"],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        deadline = time.monotonic() + timeout
        assert self.proc.stdout is not None
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError(f"sim-robot exited with {self.proc.wait()}")
            if "listening on" in line:
                self.port = int(line.rsplit(":", 1)[1])
                return self
        raise RuntimeError("sim-robot did not start")

    def kill(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait(timeout=10)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.kill()


class FaultProxy:
    """A line-level TCP proxy between a client and the robot server.

    ``corrupt_next_reply()`` replaces the next reply line with garbage; ``delay_next_reply(s)``
    holds the next reply for ``s`` seconds. Everything else passes through unchanged.
    """

    def __init__(self, upstream_port: int) -> None:
        self.upstream = ("127.0.0.1", upstream_port)
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self._lock = threading.Lock()
        self._fault: tuple[str, float] | None = None
        self.injected: list[str] = []
        self._closing = False
        self._thread = threading.Thread(target=self._accept, daemon=True)
        self._thread.start()

    def corrupt_next_reply(self) -> None:
        with self._lock:
            self._fault = ("corrupt", 0.0)

    def delay_next_reply(self, seconds: float) -> None:
        with self._lock:
            self._fault = ("delay", seconds)

    @property
    def pending(self) -> bool:
        with self._lock:
            return self._fault is not None

    def _accept(self) -> None:
        while not self._closing:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            upstream = socket.create_connection(self.upstream)
            threading.Thread(target=self._pump, args=(client, upstream), daemon=True).start()

    def _pump(self, client: socket.socket, upstream: socket.socket) -> None:
        sel = selectors.DefaultSelector()
        sel.register(client, selectors.EVENT_READ, upstream)
        sel.register(upstream, selectors.EVENT_READ, client)
        buf = b""
        try:
            while not self._closing:
                for key, _ in sel.select(timeout=0.1):
                    src: socket.socket = key.fileobj  # type: ignore[assignment]
                    data = src.recv(65536)
                    if not data:
                        return
                    if src is client:
                        upstream.sendall(data)
                        continue
                    buf += data
                    while b"\n" in buf:
                        line, _, buf = buf.partition(b"\n")
                        client.sendall(self._apply(line) + b"\n")
        except OSError:
            return
        finally:
            for s in (client, upstream):
                with contextlib.suppress(OSError):
                    s.close()

    def _apply(self, line: bytes) -> bytes:
        with self._lock:
            fault, self._fault = self._fault, None
        if fault is None:
            return line
        kind, seconds = fault
        self.injected.append(kind)
        if kind == "corrupt":
            return b'{"v": 1, "id": oops, this is not JSON'
        time.sleep(seconds)
        return line

    def close(self) -> None:
        self._closing = True
        with contextlib.suppress(OSError):
            self.listener.close()


def wait_until(predicate, timeout: float, interval: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())
