"""``viz.serve``: the animation in a live Meshcat server bound to one address (loopback)."""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping
from pathlib import Path

import meshcat
import numpy as np
import zmq
from numpy.typing import ArrayLike

from singav._deprecation import renamed_keyword
from singav.viz import _data
from singav.viz.export import check_inputs, populate

_SERVER_SCRIPT = Path(__file__).with_name("_server.py")


class LiveViewer:
    """A running Meshcat server (a child process) and a visualizer connected to it.

    Attributes:
        url: the page to open in a browser (``http://<host>:<port>/static/``).
        host, port: the address the web server is bound to.
        zmq_url: the server's ZMQ command socket (always on 127.0.0.1).
        process: the server's :class:`subprocess.Popen`; ``pid`` its process id.
        visualizer: a ``meshcat.Visualizer`` connected to it (``None`` once closed).

    The server is terminated by :meth:`close`, on leaving a ``with`` block, at interpreter
    exit, and by itself when this process dies (it exits when its standard input closes).
    """

    def __init__(self, process: subprocess.Popen, zmq_url: str, url: str, host: str,
                 port: int, log_path: Path, visualizer: meshcat.Visualizer) -> None:
        self.process = process
        self.zmq_url = zmq_url
        self.url = url
        self.host = host
        self.port = port
        self.log_path = log_path
        self.visualizer: meshcat.Visualizer | None = visualizer
        self.frame_times: np.ndarray | None = None
        atexit.register(self.close)

    @property
    def pid(self) -> int:
        """The process id of the server."""
        return self.process.pid

    @property
    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.poll() is None

    def wait(self, timeout: float | None = None) -> int | None:
        """Block until the server exits (or ``timeout`` s pass); its exit code, or ``None``."""
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def close(self) -> None:
        """Disconnect and terminate the server process (idempotent)."""
        atexit.unregister(self.close)
        if self.visualizer is not None:
            with contextlib.suppress(Exception):
                self.visualizer.window.zmq_socket.close(linger=0)
            self.visualizer = None
        _stop(self.process)
        with contextlib.suppress(OSError):
            self.log_path.unlink()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.alive else "stopped"
        return f"LiveViewer({self.url!r}, pid={self.pid}, {state})"


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        with contextlib.suppress(OSError):
            process.stdin.close()
        process.terminate()
        try:
            process.wait(5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    for stream in (process.stdin, process.stdout):
        with contextlib.suppress(Exception):
            stream.close()


def start_server(host: str = "127.0.0.1", port: int | None = None,
                 timeout: float = 30.0) -> LiveViewer:
    """Start an empty Meshcat server whose web page is served on ``host`` only.

    Args:
        host: address to bind the web server to (default loopback; pass another address,
            e.g. ``"0.0.0.0"``, only on purpose: the viewer has no authentication).
        port: web port; ``None`` or 0 picks a free one.
        timeout: seconds to wait for the server to come up.

    Raises:
        ValueError: bad host or port. RuntimeError: the server did not start.
    """
    if not isinstance(host, str) or not host.strip():
        raise ValueError(f"host must be a non-empty string, got {host!r}")
    if port is not None and (isinstance(port, bool) or not isinstance(port, int)
                             or not 0 <= port <= 65535):
        raise ValueError(f"port must be None or an int in [0, 65535], got {port!r}")
    fd, log_name = tempfile.mkstemp(prefix="singav-meshcat-", suffix=".log")
    log_path = Path(log_name)
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    with os.fdopen(fd, "wb") as log:
        process = subprocess.Popen(
            [sys.executable, "-u", str(_SERVER_SCRIPT), "--host", host,
             "--port", str(0 if port is None else port)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=log, env=env,
            start_new_session=True)
    lines: queue.Queue[str | None] = queue.Queue()

    def read() -> None:
        for raw in process.stdout:
            lines.put(raw.decode("utf-8", "replace").strip())
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    found: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    try:
        while len(found) < 2:
            try:
                line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise RuntimeError(f"meshcat server did not start within {timeout:g} s") from None
            if line is None:
                process.wait(5.0)
                raise RuntimeError(f"meshcat server exited with code {process.returncode}: "
                                   f"{log_path.read_text(errors='replace')[-2000:]}")
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                found[key] = value
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
            vis = meshcat.Visualizer(zmq_url=found["zmq_url"])
        vis.window.zmq_socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
        vis.window.zmq_socket.setsockopt(zmq.LINGER, 0)
    except BaseException:
        _stop(process)
        with contextlib.suppress(OSError):
            log_path.unlink()
        raise
    url = found["web_url"]
    bound = int(url.rsplit(":", 1)[1].split("/", 1)[0])
    return LiveViewer(process, found["zmq_url"], url, host, bound, log_path, vis)


def serve(
    arm,
    t: ArrayLike,
    runs: Mapping[str, ArrayLike],
    *,
    desired: ArrayLike | None = None,
    eps: ArrayLike | None = None,
    fps: float = 30.0,
    spacing: float | None = None,
    warn_ratio: float = 10.0,
    play: bool = True,
    repetitions: int = 1,
    host: str = "127.0.0.1",
    port: int | None = None,
    timeout: float = 30.0,
    epsilon: ArrayLike | None = None,
) -> LiveViewer:
    """Show the animation of :func:`viz.animate` in a live Meshcat server.

    The server runs in a child process with its web page bound to ``host`` only (127.0.0.1 by
    default; meshcat's own server would listen on every interface). Point a browser at the
    returned viewer's ``url``; the animation starts when the page connects (``play``). Close
    the viewer (``close()`` or ``with``) to stop the server; it is also stopped at exit.

    Args: as :func:`viz.animate` (t in s, runs' Q in rad, desired in m, eps in m, m, 1),
        plus ``host`` / ``port`` (``None``: any free port) and ``timeout`` (s) for start-up;
        ``epsilon`` is the deprecated spelling of ``eps``.

    Raises:
        ValueError: bad inputs (checked before the server starts). RuntimeError: no server.
    """
    eps = renamed_keyword(eps, epsilon, "epsilon", "eps", "serve")
    if eps is None:
        eps = _data.default_eps(arm)
    fps = _data.check_positive(fps, "fps")
    inputs = check_inputs(arm, t, runs, desired, eps, spacing, warn_ratio)  # fail first
    viewer = start_server(host, port, timeout)
    try:
        viewer.frame_times = populate(viewer.visualizer, arm, inputs, fps, play,
                                      repetitions).times
    except BaseException:
        viewer.close()
        raise
    return viewer
