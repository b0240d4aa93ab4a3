"""Pictures of the world: an RGB array drawn with numpy, and a window where a display exists.

`render_mode="rgb_array"` is what video recorders, `gymnasium.utils.play` and
stable-baselines3's `make_vec_env` ask for; drawing it with numpy keeps the engine free of
a drawing library. `"human"` shows the same picture in a pygame window (pygame is optional:
`pip install pygame`); without a display or without pygame it says so once and prints the
text grid instead, so a headless run never crashes on it.
"""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np

from engine.world.maps import WorldMap

CELL_PIXELS = 32
"""The side of one cell in the picture, in pixels (a 4x4 map is 128 x 128)."""

COLOURS: dict[str, tuple[int, int, int]] = {
    "ice": (214, 234, 248),
    "track": (174, 203, 232),
    "start": (236, 236, 236),
    "hole": (34, 45, 66),
    "goal": (76, 175, 80),
    "grid": (96, 110, 128),
    "agent": (255, 152, 0),
    "monster": (198, 40, 40),
}
"""The colour of each thing drawn (RGB); agent and monster also differ in shape."""


def rgb_frame(world_map: WorldMap, agent: int, monster: int) -> np.ndarray:
    """The grid as an image, uint8 `(nrow * 32, ncol * 32, 3)`, rows top to bottom.

    The agent is an orange disc, the monster a red square; on one cell, the square is drawn
    first and the disc over it, so both stay visible.
    """
    size = CELL_PIXELS
    frame = np.empty((world_map.nrow * size, world_map.ncol * size, 3), dtype=np.uint8)
    track = set(world_map.track)
    for cell in range(world_map.ncells):
        row, col = world_map.row_col(cell)
        letter = world_map.letter(cell)
        kind = {"H": "hole", "G": "goal", "S": "start"}.get(letter, "ice")
        if kind == "ice" and cell in track:
            kind = "track"
        frame[row * size : (row + 1) * size, col * size : (col + 1) * size] = COLOURS[kind]
    frame[::size, :] = COLOURS["grid"]
    frame[:, ::size] = COLOURS["grid"]
    _draw_square(frame, *world_map.row_col(monster))
    _draw_disc(frame, *world_map.row_col(agent))
    return frame


def _draw_square(frame: np.ndarray, row: int, col: int) -> None:
    size, inset = CELL_PIXELS, CELL_PIXELS // 5
    top, left = row * size + inset, col * size + inset
    frame[top : top + size - 2 * inset, left : left + size - 2 * inset] = COLOURS["monster"]


def _draw_disc(frame: np.ndarray, row: int, col: int) -> None:
    size = CELL_PIXELS
    centre = (size - 1) / 2
    ys, xs = np.mgrid[0:size, 0:size]
    disc = (ys - centre) ** 2 + (xs - centre) ** 2 <= (size * 0.3) ** 2
    block = frame[row * size : (row + 1) * size, col * size : (col + 1) * size]
    block[disc] = COLOURS["agent"]


def display_available() -> bool:
    """Whether a window can be opened: always on Windows and macOS; elsewhere, with an X or
    Wayland display, or an SDL video driver chosen by hand (e.g. "dummy" in tests)."""
    if sys.platform in ("win32", "darwin"):
        return True
    return any(os.environ.get(name) for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"))


class HumanWindow:
    """The window of `render_mode="human"`: opened on the first frame, closed by `close()`.

    Falls back to printing the text grid, with one warning saying why, when there is no
    display or no pygame.
    """

    def __init__(self, fps: int) -> None:
        self.fps = fps
        self.fallback_reason: str | None = None
        self._pygame: Any = None
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray, text: str) -> None:
        """Draw one frame (or print `text` when no window can be had)."""
        if self._screen is None and self.fallback_reason is None:
            self._open(frame.shape[1], frame.shape[0])
        if self._screen is None:
            print(text, flush=True)
            return
        pygame = self._pygame
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(self.fps)

    def _open(self, width: int, height: int) -> None:
        from gymnasium import logger

        if not display_available():
            self.fallback_reason = "no display (DISPLAY is not set)"
        else:
            try:
                import pygame
            except ImportError:
                self.fallback_reason = "pygame is not installed (pip install pygame)"
            else:
                pygame.init()
                pygame.display.init()
                self._screen = pygame.display.set_mode((width, height))
                pygame.display.set_caption("Wumpus World")
                self._clock = pygame.time.Clock()
                self._pygame = pygame
        if self.fallback_reason is not None:
            logger.warn(
                f"render_mode='human': {self.fallback_reason}; printing the grid as text instead"
            )

    def close(self) -> None:
        """Close the window if one is open."""
        if self._pygame is not None:
            self._pygame.display.quit()
            self._pygame.quit()
        self._pygame = self._screen = self._clock = None
