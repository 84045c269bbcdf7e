"""The self-contained page of a scene: meshcat's scene tree kept offline, and its HTML."""

from __future__ import annotations

import base64
import os

import meshcat
import umsgpack
from meshcat.servers.tree import SceneTree, find_node, walk


class OfflineWindow:
    """Stands in for ``meshcat.visualizer.ViewerWindow`` without any server or socket.

    It keeps the scene tree the way meshcat's ZMQ server does (set_object replaces an object and
    its properties, set_property appends, delete prunes) and produces the same self-contained
    page from :meth:`get_scene`, so ``meshcat.Visualizer(window=OfflineWindow()).static_html()``
    works with nothing running.
    """

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.web_url = ""
        self.zmq_url = ""
        self.server_proc = None

    def send(self, command) -> None:
        data = command.lower()
        cmd = data["type"]
        path = [p for p in data["path"].split("/") if p]
        blob = umsgpack.packb(data)
        if cmd == "set_transform":
            find_node(self.tree, path).transform = blob
        elif cmd == "set_object":
            node = find_node(self.tree, path)
            node.object = blob
            node.properties = []
        elif cmd == "set_property":
            find_node(self.tree, path).properties.append(blob)
        elif cmd == "set_animation":
            find_node(self.tree, path).animation = blob
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise ValueError(f"unsupported meshcat command {cmd!r} for a static scene")

    def get_scene(self) -> str:
        commands = []
        for node in walk(self.tree):
            blobs = ([node.object] if node.object is not None else []) + list(node.properties)
            blobs += [b for b in (node.transform, node.animation) if b is not None]
            commands.extend(_js_command(b) for b in blobs)
        js = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
        with open(js, encoding="utf-8") as f:
            main_js = f.read()
        return _PAGE.format(mainminjs=main_js, commands="".join(commands))

    def close(self) -> None:
        pass


def _js_command(blob: bytes) -> str:
    return ("fetch(\"data:application/octet-binary;base64,{}\")"
            ".then(res => res.arrayBuffer())"
            ".then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
            ).format(base64.b64encode(blob).decode("ascii"))


# Same page as meshcat's server's get_scene; commands are applied in order (fetch of data: URLs
# resolves in order of creation in Chromium and Firefox).
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset=utf-8><title>singav: singular-region animation</title></head>
<body>
<div id="meshcat-pane"></div>
<script>
{mainminjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
<style>
body {{margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
<script id="embedded-json"></script>
</body>
</html>
"""
