"""viz: Meshcat animations of singav runs along a path.

* :func:`animate` writes a self-contained HTML page (no server needed to view it).
* :func:`serve` shows the same animation in a live Meshcat server bound to 127.0.0.1.

Units: t in s, joint angles in rad, positions in m; epsilon = (eps1 [m], eps2 [m], eps3 [1]).
"""

from singav.viz.export import PAPER_EPSILON, animate, visual_model
from singav.viz.live import LiveViewer, serve, start_server

__all__ = ["PAPER_EPSILON", "LiveViewer", "animate", "serve", "start_server", "visual_model"]
