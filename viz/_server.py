"""Meshcat's ZMQ/web bridge with its web server bound to one address.

Run as a script (``python viz/_server.py --host 127.0.0.1 --port 0``); it imports only meshcat
and tornado. meshcat 0.3.2's own server calls tornado's ``app.listen(port)`` without an address
and so listens on every interface; here the application's ``listen`` binds sockets to ``--host``
only (tornado.netutil.bind_sockets) and the ZMQ socket is bound to 127.0.0.1. It prints
``zmq_url=...`` and ``web_url=...`` on stdout, then serves until it is terminated or its
standard input closes (the parent died or closed the pipe).
"""

from __future__ import annotations

import argparse
import os
import sys
import threading

import tornado.httpserver
import tornado.netutil
from meshcat.servers.zmqserver import ZMQWebSocketBridge


class BoundBridge(ZMQWebSocketBridge):
    """ZMQWebSocketBridge whose web server listens on ``web_host`` only."""

    def __init__(self, web_host: str, port: int | None) -> None:
        self._web_host = web_host
        self._bound_port: int | None = None
        super().__init__(zmq_url=None, host="127.0.0.1", port=port)
        if self._bound_port is not None:
            self.fileserver_port = self._bound_port
        host = f"[{web_host}]" if ":" in web_host else web_host
        self.web_url = f"http://{host}:{self.fileserver_port}/static/"

    def make_app(self):
        app = super().make_app()

        def listen(port: int, **kwargs):
            sockets = tornado.netutil.bind_sockets(port, address=self._web_host)
            server = tornado.httpserver.HTTPServer(app, **kwargs)
            server.add_sockets(sockets)
            self._bound_port = sockets[0].getsockname()[1]
            return server

        app.listen = listen
        return app


def _exit_when_stdin_closes() -> None:
    try:
        sys.stdin.buffer.read()
    finally:
        os._exit(0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1", help="address the web server binds to")
    parser.add_argument("--port", type=int, default=None,
                        help="web port (0: any free port; default: first free from 7000)")
    parser.add_argument("--no-stdin-watch", action="store_true",
                        help="keep running when standard input closes")
    args = parser.parse_args(argv)
    bridge = BoundBridge(args.host, args.port)
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}", flush=True)
    sys.stdout = sys.stderr  # nobody reads stdout any more: keep later prints off the pipe
    if not args.no_stdin_watch:
        threading.Thread(target=_exit_when_stdin_closes, daemon=True).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
