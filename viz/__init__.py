"""viz: Meshcat animations of singav runs along a path.

* :func:`animate` writes a self-contained HTML page (no server needed to view it).
* :func:`serve` shows the same animation in a live Meshcat server bound to 127.0.0.1.

Units: t in s, joint angles in rad, positions in m; eps = (eps1 [m], eps2 [m], eps3 [1]).
"""

from typing import Any

from singav._deprecation import renamed_attribute
from singav.params import PAPER_EPS
from singav.viz._meshes import check_meshes
from singav.viz.export import animate, visual_model
from singav.viz.live import LiveViewer, serve, start_server

__all__ = ["LiveViewer", "animate", "check_meshes", "serve", "start_server", "visual_model"]


def __getattr__(name: str) -> Any:
    return renamed_attribute(__name__, name,
                             {"PAPER_EPSILON": ("singav.params.PAPER_EPS", PAPER_EPS)})
