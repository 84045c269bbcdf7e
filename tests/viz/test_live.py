"""viz.serve: a live Meshcat server bound to 127.0.0.1 only, always terminated.

Reachability from outside is checked by connecting to the port on a non-loopback address of
this machine (from ``ip -4 -o addr``, else the address a UDP socket would route from); with no
such address only the listening-socket check (/proc/net/tcp{,6}) applies. The page check in
Chromium follows the rules of tests/test_viz.py (fails without it when CI=true, else skips).
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
import urllib.request

import numpy as np
import pytest
from helpers import CHROMIUM, CHROMIUM_ARGS, VIEWPORT, require_chromium, synthetic_runs

from singav import viz


def non_loopback_ipv4() -> str | None:
    """An IPv4 address of this machine that is not loopback, or ``None``."""
    ip = shutil.which("ip")
    if ip:
        out = subprocess.run([ip, "-4", "-o", "addr", "show"], capture_output=True, text=True,
                             check=False).stdout
        for line in out.splitlines():
            parts = line.split()
            if "inet" in parts:
                addr = parts[parts.index("inet") + 1].split("/")[0]
                if not addr.startswith("127."):
                    return addr
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))  # no packet is sent for UDP connect
            addr = s.getsockname()[0]
    except OSError:
        return None
    return None if addr.startswith("127.") or addr == "0.0.0.0" else addr


def listening_addresses(port: int) -> list[str]:
    """Local addresses (hex, as in /proc/net/tcp*) with a socket listening on ``port``."""
    found = []
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(name):
            continue
        with open(name) as f:
            next(f)
            for line in f:
                fields = line.split()
                addr, hexport = fields[1].rsplit(":", 1)
                if int(hexport, 16) == port and fields[3] == "0A":  # 0A: LISTEN
                    found.append(addr)
    return found


def pid_gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.fixture(scope="module")
def data(paper6r):
    return synthetic_runs(paper6r)


@pytest.fixture
def viewer(paper6r, data):
    t, runs, desired = data
    v = viz.serve(paper6r, t, runs, desired=desired, fps=15)
    try:
        yield v
    finally:
        v.close()
    assert pid_gone(v.pid)


def test_serves_page_on_loopback(viewer):
    assert viewer.url.startswith("http://127.0.0.1:") and viewer.url.endswith("/static/")
    assert viewer.alive and viewer.host == "127.0.0.1"
    with urllib.request.urlopen(viewer.url, timeout=10) as r:
        assert r.status == 200
        assert b"MeshCat" in r.read()


def test_port_not_reachable_from_other_addresses(viewer):
    addrs = listening_addresses(viewer.port)
    if os.path.exists("/proc/net/tcp"):
        assert addrs == ["0100007F"], addrs  # 127.0.0.1 only; nothing on 0.0.0.0 or ::
    zmq_port = int(viewer.zmq_url.rsplit(":", 1)[1])
    if os.path.exists("/proc/net/tcp"):
        assert listening_addresses(zmq_port) == ["0100007F"]
    other = non_loopback_ipv4()
    if other is None:
        pytest.skip("no non-loopback IPv4 address: only the listening-socket check applies")
    for port in (viewer.port, zmq_port):
        with pytest.raises(ConnectionRefusedError):
            socket.create_connection((other, port), timeout=5).close()


def test_close_terminates_server_even_after_an_error(paper6r, data):
    t, runs, _ = data
    with pytest.raises(RuntimeError, match="boom"), \
            viz.serve(paper6r, t, {"a": runs["exp-DLS"]}, fps=5) as v:
        pid = v.pid
        assert v.alive
        raise RuntimeError("boom")
    assert not v.alive and pid_gone(pid)
    v.close()  # idempotent


def test_server_exits_when_its_parent_goes_away():
    v = viz.start_server()
    try:
        v.process.stdin.close()  # what the parent's death does to the pipe
        assert v.wait(10.0) is not None
        assert pid_gone(v.pid)
    finally:
        v.close()


def test_explicit_port_and_bad_host(paper6r):
    with socket.socket() as s:  # a free port, probably
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with viz.start_server(port=port) as v:
        assert v.port == port and v.url == f"http://127.0.0.1:{port}/static/"
    with pytest.raises(ValueError):
        viz.start_server(host="")
    with pytest.raises(RuntimeError):  # unresolvable address: the server cannot bind
        viz.start_server(host="no-such-host.invalid", timeout=20)


def test_live_page_receives_the_animation(viewer):
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = b.new_page(viewport=VIEWPORT)
            t0 = time.monotonic()
            page.goto(viewer.url)
            page.wait_for_function(
                "() => window.viewer && viewer.animator && viewer.animator.duration > 3.9",
                timeout=30_000)
            assert time.monotonic() - t0 < 30
            n = page.evaluate("() => viewer.animator.actions.length")
            assert n > 10
        finally:
            b.close()
    assert np.isclose(viewer.frame_times[-1], 4.0)
