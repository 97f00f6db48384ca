"""The renderer draws off screen without a display and in a (dummy) pygame window."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("pygame")

from fallenv.render import Frame, Renderer  # noqa: E402 - after the skip on a missing pygame

STANDING = Frame(
    joints=((0.0, 1.4), (0.0, 0.87)),  # shoulder, hand: the paper's body upright, arms down
    force_x=0.0,
    force_y=0.0,
    t=0.0,
    in_contact=False,
    peak_force_y=0.0,
    body_weight=671.0,
    torques=(("shoulder", 0.0),),
)
# Body 1 low and the arm reaching forward so that the hand is at the ground.
FALLEN = Frame(
    joints=((1.3375, 0.4137), (1.6688, 0.0)),
    force_x=-150.0,
    force_y=1400.0,
    t=0.412,
    in_contact=True,
    peak_force_y=1530.0,
    body_weight=671.0,
    torques=(("shoulder", 35.0),),
    label="fallen",
)


@pytest.fixture(scope="module")
def renderer() -> Renderer:
    return Renderer()


def test_rgb_array_shape_and_dtype(renderer: Renderer) -> None:
    image = renderer.rgb_array(STANDING)
    assert image.dtype == np.uint8
    assert image.shape == (400, 600, 3)


def test_custom_size() -> None:
    image = Renderer(width=320, height=240).rgb_array(FALLEN)
    assert image.shape == (240, 320, 3)


def test_image_is_not_blank(renderer: Renderer) -> None:
    image = renderer.rgb_array(STANDING)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10


def test_standing_and_fallen_differ(renderer: Renderer) -> None:
    standing = renderer.rgb_array(STANDING).astype(int)
    fallen = renderer.rgb_array(replace(FALLEN, force_x=0.0, force_y=0.0)).astype(int)
    assert np.count_nonzero(np.abs(standing - fallen).sum(axis=2)) > 1000


def test_force_arrow_changes_pixels(renderer: Renderer) -> None:
    no_force = renderer.rgb_array(replace(FALLEN, force_x=0.0, force_y=0.0))
    with_force = renderer.rgb_array(FALLEN)
    # Only the drawing, not the text panel, must differ: compare below the panel.
    below_panel = slice(150, None)
    diff = np.abs(no_force[below_panel].astype(int) - with_force[below_panel].astype(int))
    assert np.count_nonzero(diff.sum(axis=2)) > 100


def test_text_changes_with_time(renderer: Renderer) -> None:
    early = renderer.rgb_array(FALLEN)
    late = renderer.rgb_array(replace(FALLEN, t=1.234))
    assert not np.array_equal(early, late)


def test_repeated_calls_return_new_arrays(renderer: Renderer) -> None:
    first = renderer.rgb_array(STANDING)
    second = renderer.rgb_array(STANDING)
    assert first is not second
    assert not np.shares_memory(first, second)
    assert np.array_equal(first, second)
    first[:] = 0  # writable, and the renderer's next image is unaffected
    assert np.array_equal(renderer.rgb_array(STANDING), second)


def test_non_finite_values_do_not_raise(renderer: Renderer) -> None:
    frame = replace(FALLEN, joints=((math.nan, 0.4), (1.6, 0.0)), force_y=math.inf)
    assert renderer.rgb_array(frame).shape == (400, 600, 3)


def test_invalid_size_rejected() -> None:
    with pytest.raises(ValueError, match="width and height"):
        Renderer(width=0)


def test_human_mode_with_dummy_driver(monkeypatch: pytest.MonkeyPatch) -> None:
    import pygame

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    renderer = Renderer(width=300, height=200)
    try:
        for t in (0.0, 0.02, 0.04):
            renderer.human(replace(FALLEN, t=t), fps=1000)
        window = pygame.display.get_surface()
        assert window is not None
        assert window.get_size() == (300, 200)
        # What is on screen is what rgb_array would give.
        shown = np.transpose(pygame.surfarray.array3d(window), (1, 0, 2))
        assert np.array_equal(shown, renderer.rgb_array(replace(FALLEN, t=0.04)))
    finally:
        renderer.close()
    assert pygame.display.get_surface() is None
    # Off-screen rendering still works after the window is gone.
    assert renderer.rgb_array(STANDING).shape == (200, 300, 3)


def test_closing_the_window_stops_human_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    import pygame

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    renderer = Renderer(width=200, height=150)
    try:
        renderer.human(FALLEN, fps=0)
        pygame.event.post(pygame.event.Event(pygame.QUIT))
        renderer.human(FALLEN, fps=0)
        assert pygame.display.get_surface() is None
        renderer.human(FALLEN, fps=0)  # stays closed instead of popping up again
        assert pygame.display.get_surface() is None
    finally:
        renderer.close()


def test_missing_pygame_message(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "pygame", None)  # makes `import pygame` raise ImportError
    with pytest.raises(ImportError, match="pip install pygame-ce"):
        Renderer().rgb_array(STANDING)


def test_draws_without_fonts(monkeypatch: pytest.MonkeyPatch) -> None:
    import pygame

    def no_font(*args: object) -> None:
        raise pygame.error("no fonts here")

    monkeypatch.setattr(pygame.font, "Font", no_font)
    image = Renderer().rgb_array(FALLEN)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10
