"""The viewer: any robot and any run, in a browser, with meshcat.

- :func:`export_html`: a run log as one self-contained HTML page playing the run
  (opens from disk, no server); :func:`export_configuration_html` for one configuration.
- :class:`LiveViewer`: meshcat's server bound to 127.0.0.1, following a run live.
- :mod:`redundo.viewer.command`: the ``redundo view`` command.

The scene (:mod:`redundo.viewer.scene`): the robot's URDF visuals, the terrain, the
CoM as a marker and its projection on the ground, the support region (green, red when
the CoM projection is outside), the feet targets and the CoM path. The core never
imports this package.
"""

from __future__ import annotations

from .errors import ViewerError
from .export import export_configuration_html, export_html, scene_html
from .live import LiveSteps, LiveViewer
from .scene import Frame, Scene, SceneDrawer, Terrain, scene_of_configuration, scene_of_run
from .server import MeshcatServer
from .visuals import RobotVisuals

__all__ = ["ViewerError", "export_html", "export_configuration_html", "scene_html", "LiveViewer",
           "LiveSteps", "MeshcatServer", "RobotVisuals", "Scene", "Frame", "SceneDrawer", "Terrain",
           "scene_of_run", "scene_of_configuration"]
