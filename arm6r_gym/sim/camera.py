"""Pictures of a world: camera matrices, headless rendering with TinyRenderer, projecting
points into an image, and the GUI's debug items (lines, sliders, buttons, text)."""

from __future__ import annotations

import numpy as np

from arm6r_gym.sim._quiet import pybullet

__all__ = ["Camera", "DebugItems", "project"]


def project(points: np.ndarray, view, proj, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (N, 2) of world points (N, 3) m in an image made with ``view`` and
    ``proj`` (:meth:`Camera.matrices`)."""
    V = np.asarray(view).reshape(4, 4).T
    P = np.asarray(proj).reshape(4, 4).T
    hom = np.column_stack([points, np.ones(len(points))]) @ (P @ V).T
    ndc = hom[:, :3] / hom[:, 3:4]
    return np.column_stack([(ndc[:, 0] + 1) * 0.5 * width, (1 - ndc[:, 1]) * 0.5 * height])


class Camera:
    """Renders one world's client."""

    def __init__(self, client):
        self._client = client

    def matrices(self, width: int, height: int, target=(0.35, 0.0, 0.2), distance: float = 1.25,
                 yaw: float = 50.0, pitch: float = -25.0) -> tuple[list, list]:
        """PyBullet view and projection matrices (column-major, 16 floats each)."""
        view = self._client.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)
        proj = self._client.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0)
        return view, proj

    def render(self, width: int = 480, height: int = 360, **camera) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 from PyBullet's TinyRenderer (works headless);
        ``camera`` keywords as :meth:`matrices`."""
        view, proj = self.matrices(width, height, **camera)
        _, _, rgba, _, _ = self._client.getCameraImage(width, height, view, proj, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]


class DebugItems:
    """The PyBullet GUI's debug items of one world: lines, sliders and buttons, text, the view."""

    def __init__(self, client):
        self._client = client

    def draw_path(self, points: np.ndarray, color=(0.1, 0.4, 0.9), width: float = 2.0) -> list[int]:
        """A polyline (N, 3) m of debug lines; returns their ids."""
        return [self._client.addUserDebugLine(list(a), list(b), list(color), width)
                for a, b in zip(points[:-1], points[1:])]

    def remove(self, ids) -> None:
        for i in ids:
            self._client.removeUserDebugItem(i)

    def slider(self, name: str, low: float, high: float, start: float) -> int:
        """A slider (a button where ``low > high``, PyBullet's convention); returns its id."""
        return self._client.addUserDebugParameter(name, low, high, start)

    def read(self, item: int) -> float:
        """A slider's value (a button's: how often it was pressed)."""
        return self._client.readUserDebugParameter(item)

    def text(self, text: str, position, replace: int = -1, color=(0.1, 0.1, 0.1), size: float = 1.3) -> int:
        """Text at ``position`` (m), replacing the item ``replace`` if it is one; returns its id."""
        return self._client.addUserDebugText(text, list(position), textColorRGB=list(color), textSize=size,
                                             replaceItemUniqueId=replace)

    def show_controls(self, distance: float = 1.3, yaw: float = 50.0, pitch: float = -25.0,
                      target=(0.3, 0.0, 0.2)) -> None:
        """The side panel of sliders on, the buffer previews off, the view on ``target``."""
        c = self._client
        c.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 1)
        for flag in (pybullet.COV_ENABLE_RGB_BUFFER_PREVIEW, pybullet.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
                     pybullet.COV_ENABLE_SEGMENTATION_MARK_PREVIEW):
            c.configureDebugVisualizer(flag, 0)
        c.resetDebugVisualizerCamera(distance, yaw, pitch, list(target))

    def connected(self) -> bool:
        """The GUI window is still open."""
        return bool(self._client.isConnected())
