"""Drawing of a fall: an off-screen RGB image or a pygame window.

Only drawing lives here, of any model: the caller passes a ``Frame`` with the pose (a chain of
joints from the feet) and the loads it already has; this module knows no model's equations.
pygame (``pip install pygame-ce``, extra ``fallenv[render]``) is imported on first use, so that
the rest of the package works without it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

# World window that must always be visible: the standing body with its head (about 1.65 m) and
# the fallen body reaching about 1.9 m forward, with a strip of ground below y = 0.
_X_MIN, _X_MAX = -0.4, 2.2
_Y_MIN, _Y_MAX = -0.15, 1.75

# Drawn at twice the size and smoothed down: cheap anti-aliasing for thick lines and circles.
_SUPERSAMPLE = 2

# 4000 N per metre of arrow is about 1 px per 20 N at the default 600 x 400; clamped so that an
# impact spike stays on screen (the text still shows the true value).
_NEWTONS_PER_METRE = 4000.0
_MAX_ARROW = 0.75  # m

_HEAD_RADIUS = 0.1  # m
_NECK = 0.03  # m, gap between the shoulder and the head circle
_BODY1_WIDTH = 0.075  # m
_BODY2_WIDTH = 0.04  # m
_JOINT_RADIUS = 0.028  # m

_SKY = (246, 248, 251)
_GROUND = (232, 224, 208)
_HATCH = (204, 192, 170)
_GROUND_LINE = (92, 84, 72)
_BODY1 = (52, 101, 164)
_HEAD = (86, 134, 196)
_BODY2 = (42, 157, 143)
_JOINT = (38, 50, 56)
_JOINT_CENTRE = (250, 250, 250)
_FORCE = (214, 64, 69)
_TEXT = (38, 50, 56)
_PANEL = (255, 255, 255, 205)


def _pygame() -> ModuleType:
    """The pygame module, imported on demand with an actionable message if it is missing."""
    # pygame prints a banner on import; it is noise inside an environment.
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError as err:
        raise ImportError(
            "fallenv rendering needs pygame: pip install pygame-ce "
            "(or install the extra: pip install 'fallenv[render]')"
        ) from err
    return pygame


@dataclass(frozen=True)
class Frame:
    """What one image shows: the pose, the ground force at the contact point and a few numbers.

    The model's environment builds it (``env.frame()``); the renderer only draws it: a chain of
    links from the feet, at the origin, through ``joints``.
    """

    joints: tuple[tuple[float, float], ...]
    """m, (x, y) of the joints from body 1's top (the shoulder) to the contact point (the hand),
    in order; the feet are at the origin."""
    force_x: float
    """N, horizontal ground force at the contact point (both hands)."""
    force_y: float
    """N, vertical ground force at the contact point (both hands)."""
    t: float
    """s, time since the start of the fall."""
    in_contact: bool
    """Whether the hand is on (in) the ground."""
    peak_force_y: float
    """N, the largest F_y so far (both hands)."""
    body_weight: float
    """N, the body weight of the figures in body weights."""
    torques: tuple[tuple[str, float], ...] = ()
    """(joint, N m) of the torques to show, e.g. ("shoulder", 35.0)."""
    label: str = ""
    """Free text shown in the bottom-left corner, e.g. the policy's name."""
    trunk_contact: tuple[float, float] | None = None
    """m, where the chest or the head is on the floor, if it is."""


RENDER_WIDTH, RENDER_HEIGHT = 600, 400
"""Pixels of a frame unless asked otherwise."""


def check_frame_size(width: int, height: int) -> None:
    """A ValueError unless width and height are whole numbers of pixels in [16, 8192]."""
    for value in (width, height):
        numeric = isinstance(value, (int, np.integer, float)) and not isinstance(value, bool)
        if (
            not numeric
            or not math.isfinite(value)
            or int(value) != value
            or not 16 <= value <= 8192
        ):
            raise ValueError(
                f"width and height must be integers in [16, 8192], got {width!r} x {height!r}"
            )


class Renderer:
    """Draws ``Frame``s at a fixed world-to-screen scale, off screen or in a window."""

    def __init__(self, width: int = RENDER_WIDTH, height: int = RENDER_HEIGHT) -> None:
        check_frame_size(width, height)
        self.width = int(width)
        self.height = int(height)
        # Same scale on both axes, the whole world window fitted and centred.
        self._scale = min(width / (_X_MAX - _X_MIN), height / (_Y_MAX - _Y_MIN))
        self._x0 = (width - self._scale * (_X_MAX - _X_MIN)) / 2 - self._scale * _X_MIN
        self._y0 = (height - self._scale * (_Y_MAX - _Y_MIN)) / 2 + self._scale * _Y_MAX
        self._background: Any = None
        self._canvas: Any = None
        self._image: Any = None
        self._fonts: tuple[Any, Any] | None = None
        self._fonts_failed = False
        self._window: Any = None
        self._clock: Any = None
        self._user_closed = False

    def rgb_array(self, frame: Frame) -> np.ndarray:
        """A new uint8 array of shape (height, width, 3) showing ``frame``; needs no display."""
        pg = _pygame()
        image = self._draw(pg, frame)
        data = pg.image.tobytes(image, "RGB")
        # frombuffer over bytes is read-only and shared; callers get their own writable copy.
        return np.frombuffer(data, dtype=np.uint8).reshape(self.height, self.width, 3).copy()

    def human(self, frame: Frame, fps: float) -> None:
        """Show ``frame`` in a pygame window, at most ``fps`` frames per second (<= 0: no limit).

        Closing the window stops human rendering until ``close()`` is called.
        """
        if self._user_closed:
            return
        pg = _pygame()
        # Another renderer (or a copy of this environment) may have shut the display down.
        if self._window is None or not pg.display.get_init():
            pg.display.init()
            pg.display.set_caption("fallenv: forward fall on outstretched hands")
            self._window = pg.display.set_mode((self.width, self.height))
            self._clock = pg.time.Clock()
        if any(event.type == pg.QUIT for event in pg.event.get()):
            self._close_window(pg)
            self._user_closed = True
            return
        self._window.blit(self._draw(pg, frame), (0, 0))
        pg.display.flip()
        if fps > 0:
            self._clock.tick(fps)

    def close(self) -> None:
        """Close the window, if one is open; off-screen rendering keeps working."""
        if self._window is not None:
            self._close_window(_pygame())
        self._user_closed = False

    def _close_window(self, pg: ModuleType) -> None:
        # Only the display: quitting all of pygame would also invalidate other renderers' fonts.
        pg.display.quit()
        self._window = None
        self._clock = None

    # World to screen -------------------------------------------------------------------------

    def _px(self, x: float, y: float) -> tuple[float, float]:
        """Supersampled screen coordinates of the world point (x, y)."""
        s = _SUPERSAMPLE
        return s * (self._x0 + self._scale * x), s * (self._y0 - self._scale * y)

    def _len(self, metres: float, minimum: float = 1.0) -> float:
        """Supersampled pixels of a world length, never thinner than ``minimum``."""
        return max(minimum, _SUPERSAMPLE * self._scale * metres)

    # Drawing ---------------------------------------------------------------------------------

    def _draw(self, pg: ModuleType, frame: Frame) -> Any:
        """The finished full-size surface for ``frame`` (reused between calls)."""
        if self._background is None:
            self._background = self._make_background(pg)
            self._canvas = self._background.copy()
            self._image = pg.Surface((self.width, self.height), 0, 32)
        canvas = self._canvas
        canvas.blit(self._background, (0, 0))
        pose_ok = bool(frame.joints) and all(math.isfinite(v) for p in frame.joints for v in p)
        if pose_ok:
            self._draw_body(pg, canvas, frame)
        pg.transform.smoothscale(canvas, (self.width, self.height), self._image)
        self._draw_text(pg, self._image, frame, pose_ok)
        return self._image

    def _make_background(self, pg: ModuleType) -> Any:
        """Sky, ground line and the hatched ground below it, drawn once."""
        w, h = self.width * _SUPERSAMPLE, self.height * _SUPERSAMPLE
        surface = pg.Surface((w, h), 0, 32)
        surface.fill(_SKY)
        ground_y = round(self._px(0.0, 0.0)[1])
        surface.fill(_GROUND, pg.Rect(0, ground_y, w, h - ground_y))
        step = max(6, round(self._len(0.06)))
        surface.set_clip(pg.Rect(0, ground_y, w, h - ground_y))
        for x in range(-h, w + h, step):
            pg.draw.line(surface, _HATCH, (x, h), (x + (h - ground_y), ground_y), _SUPERSAMPLE)
        surface.set_clip(None)
        pg.draw.line(surface, _GROUND_LINE, (0, ground_y), (w, ground_y), 2 * _SUPERSAMPLE)
        return surface

    def _draw_body(self, pg: ModuleType, canvas: Any, frame: Frame) -> None:
        joints = frame.joints
        points = [self._px(0.0, 0.0)] + [self._px(x, y) for x, y in joints]
        # The head is decorative: a circle on body 1's axis just past the shoulder.
        length = math.hypot(*joints[0])
        reach = (length + _NECK + _HEAD_RADIUS) / length if length > 0 else 0.0
        head = self._px(reach * joints[0][0], reach * joints[0][1])

        pg.draw.circle(canvas, _HEAD, head, self._len(_HEAD_RADIUS))
        _thick_line(pg, canvas, _BODY1, points[0], points[1], self._len(_BODY1_WIDTH))
        for a, b in zip(points[1:-1], points[2:], strict=True):
            _thick_line(pg, canvas, _BODY2, a, b, self._len(_BODY2_WIDTH))
        hand = points[-1]
        self._draw_force(pg, canvas, hand, frame)
        joint = self._len(_JOINT_RADIUS, 2.0)
        for point in points:
            pg.draw.circle(canvas, _JOINT, point, joint)
            pg.draw.circle(canvas, _JOINT_CENTRE, point, joint * 0.45)
        ring = max(1, round(joint * 0.35))
        if frame.in_contact:
            pg.draw.circle(canvas, _FORCE, hand, joint * 1.6, ring)
        if frame.trunk_contact is not None:
            pg.draw.circle(canvas, _FORCE, self._px(*frame.trunk_contact), joint * 2.2, ring)

    def _draw_force(
        self, pg: ModuleType, canvas: Any, hand: tuple[float, float], frame: Frame
    ) -> None:
        fx, fy = frame.force_x, frame.force_y
        if not (math.isfinite(fx) and math.isfinite(fy)):
            return
        magnitude = math.hypot(fx, fy)
        length = self._len(min(magnitude / _NEWTONS_PER_METRE, _MAX_ARROW), 0.0)
        if length < 1.0:
            return
        ux, uy = fx / magnitude, -fy / magnitude  # screen y points down
        head_len = min(length, self._len(0.07, 6.0))
        head_half = 0.55 * head_len
        tip = (hand[0] + ux * length, hand[1] + uy * length)
        base = (tip[0] - ux * head_len, tip[1] - uy * head_len)
        if length > head_len:
            _thick_line(pg, canvas, _FORCE, hand, base, self._len(0.018, 2.0), rounded=False)
        pg.draw.polygon(
            canvas,
            _FORCE,
            [
                tip,
                (base[0] - uy * head_half, base[1] + ux * head_half),
                (base[0] + uy * head_half, base[1] - ux * head_half),
            ],
        )

    def _draw_text(self, pg: ModuleType, image: Any, frame: Frame, pose_ok: bool) -> None:
        fonts = self._get_fonts(pg)
        if fonts is None:
            return
        font, small = fonts
        per_hand = frame.force_y / 2
        weight = frame.body_weight
        lines = [
            f"t = {frame.t:.3f} s" + ("   hand on ground" if frame.in_contact else ""),
            f"Fy = {frame.force_y:.0f} N  ({per_hand:.0f} N per hand)",
            f"Fx = {frame.force_x:.0f} N",
            f"peak Fy = {frame.peak_force_y:.0f} N = {frame.peak_force_y / weight:.2f} BW"
            f"  ({frame.peak_force_y / 2:.0f} N per hand)",
        ]
        lines += [f"{joint} torque = {value:+.1f} N m" for joint, value in frame.torques]
        if frame.trunk_contact is not None:
            lines.append("trunk on ground")
        if not pose_ok:
            lines.append("pose is not finite")
        rendered = [font.render(line, True, _TEXT) for line in lines]
        pad = max(3, self.height // 80)
        spacing = font.get_linesize()
        panel_w = max(r.get_width() for r in rendered) + 2 * pad
        panel_h = spacing * len(rendered) + 2 * pad
        left = max(0, self.width - panel_w - pad)
        panel = pg.Surface((panel_w, panel_h), pg.SRCALPHA)
        panel.fill(_PANEL)
        image.blit(panel, (left, pad))
        for i, r in enumerate(rendered):
            image.blit(r, (left + pad, 2 * pad + i * spacing))
        if frame.label:
            label = small.render(frame.label, True, _TEXT)
            image.blit(label, (pad, self.height - label.get_height() - pad))

    def _get_fonts(self, pg: ModuleType) -> tuple[Any, Any] | None:
        """Main and label fonts, or None where pygame has no working font module."""
        if self._fonts_failed:
            return None
        try:
            # Someone may have quit the font module since; old Font objects would then fail.
            if self._fonts is None or not pg.font.get_init():
                pg.font.init()
                size = max(10, round(self.height / 24))
                self._fonts = (pg.font.Font(None, size), pg.font.Font(None, round(size * 0.9)))
        except (ImportError, NotImplementedError, OSError, pg.error):
            self._fonts_failed = True
            self._fonts = None
        return self._fonts


def _thick_line(
    pg: ModuleType,
    surface: Any,
    colour: tuple[int, int, int],
    start: tuple[float, float],
    end: tuple[float, float],
    width: float,
    rounded: bool = True,
) -> None:
    """A line of any width as a filled quadrilateral (pygame's wide lines have ragged ends)."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    half = width / 2
    if length > 0:
        nx, ny = -dy / length * half, dx / length * half
        pg.draw.polygon(
            surface,
            colour,
            [
                (start[0] + nx, start[1] + ny),
                (end[0] + nx, end[1] + ny),
                (end[0] - nx, end[1] - ny),
                (start[0] - nx, start[1] - ny),
            ],
        )
    if rounded:
        pg.draw.circle(surface, colour, start, half)
        pg.draw.circle(surface, colour, end, half)
