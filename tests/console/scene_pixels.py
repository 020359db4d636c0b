"""Reading a console screenshot: where a task-frame point lands on the 3D canvas, and colour masks.

viser draws with a perspective camera (75 deg vertical field of view by default) at the pose the
console gives it (``console.camera.view_preset``); :func:`project` applies the same pinhole model.
"""

from __future__ import annotations

import io

import numpy as np

FOV_Y_RAD = np.deg2rad(75.0)


def project(points, pose, width: int, height: int) -> np.ndarray:
    """Pixel (u, v) of each task-frame point (n, 3) (m) for a CameraPose on a width x height canvas."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (pose.position, pose.look_at, pose.up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    p = np.atleast_2d(np.asarray(points, dtype=np.float64)) - eye
    x, y, z = p @ right, p @ true_up, p @ forward
    f = (height / 2) / np.tan(FOV_Y_RAD / 2)
    return np.stack([width / 2 + f * x / z, height / 2 - f * y / z], axis=1)


def box_corners(center, size) -> np.ndarray:
    c, s = np.asarray(center, dtype=np.float64), np.asarray(size, dtype=np.float64) / 2
    return np.array([c + s * [i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])


def canvas_rgb(page) -> tuple[np.ndarray, dict]:
    """The 3D canvas as an (h, w, 3) uint8 array, and its bounding box on the page."""
    from PIL import Image

    box = page.locator("canvas").first.bounding_box()
    png = page.screenshot(clip=box)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")), box


def particle_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels in the particles' violet..pink hues: blue and red well above green."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (b > g + 60) & (r > g + 40)


def block_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels of the red block: red dominant, blue about as strong as green (not the gripper's orange)."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > 110) & (g < 0.5 * r) & (b >= 0.7 * g) & (b < 0.5 * r)
