"""What changes every frame besides the crane: texts, the traces up to t, their dots (Pillow).

Matplotlib lays out and rasterises a text artist in about a millisecond, more than all the
moving shapes of the crane together, and redrawing a growing line costs more every frame.
These parts are therefore drawn with Pillow onto the blitted frame: their pixel positions are
computed once from the figure's transforms (:meth:`TextSlot.resolve`, :meth:`Trace.resolve`),
the font is matplotlib's own DejaVu family.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["TextSlot", "Trace", "rgb255"]


def rgb255(color: str) -> tuple[int, int, int]:
    """A matplotlib colour as an (r, g, b) triple of 0-255 integers."""
    from matplotlib import colors

    r, g, b = colors.to_rgb(color)
    return round(255 * r), round(255 * g), round(255 * b)


def _font(size_pt: float, dpi: float, mono: bool = False, bold: bool = False) -> Any:
    from matplotlib import font_manager
    from PIL import ImageFont

    family = "DejaVu Sans Mono" if mono else "DejaVu Sans"
    prop = font_manager.FontProperties(family=family, weight="bold" if bold else "normal")
    return ImageFont.truetype(font_manager.findfont(prop), max(6, round(size_pt * dpi / 72.0)))


@dataclass
class TextSlot:
    """A (possibly multi-line) text at a fixed place, optionally on a white box.

    Attributes
    ----------
    transform : matplotlib transform
        Maps ``xy`` to display pixels (``ax.transAxes``, ``fig.transFigure``).
    xy : tuple of float
        Anchor point in the transform's coordinates.
    anchor : str
        Pillow text anchor (``"la"``: left, ascender; ``"ra"``: right, ascender).
    color : str
        Text colour.
    size_pt : float
        Font size [pt].
    mono, bold, box : bool
        Monospaced font (aligned columns), bold, white box behind the text.
    text : str
        The text drawn at the next frame ("" draws nothing).
    """

    transform: Any
    xy: tuple[float, float]
    anchor: str
    color: str
    size_pt: float
    mono: bool = False
    bold: bool = False
    box: bool = False
    text: str = ""
    _px: tuple[float, float] = (0.0, 0.0)
    _font: Any = None
    _fill: tuple[int, int, int] = (0, 0, 0)

    def resolve(self, height: int, dpi: float) -> None:
        """Fix the pixel position and the font once the figure is laid out."""
        x, y = self.transform.transform(self.xy)
        self._px = (float(x), float(height - y))  # Agg's origin is bottom-left, images top-left
        self._font = _font(self.size_pt, dpi, self.mono, self.bold)
        self._fill = rgb255(self.color)

    def move_to(self, x: float, y: float) -> None:
        """Place the text at pixel (x, y) of the image (origin top-left)."""
        self._px = (float(x), float(y))

    def draw(self, draw: Any) -> None:
        """Draw the current text with ``draw`` (a :class:`PIL.ImageDraw.ImageDraw`)."""
        if not self.text:
            return
        kw = {"font": self._font, "anchor": self.anchor, "spacing": 2}
        if self.box:
            x0, y0, x1, y1 = draw.multiline_textbbox(self._px, self.text, **kw)
            draw.rectangle((x0 - 4, y0 - 3, x1 + 4, y1 + 3), fill=(255, 255, 255),
                           outline=(170, 170, 170))  # fmt: skip
        draw.multiline_text(self._px, self.text, fill=self._fill, **kw)


@dataclass
class Trace:
    """One output of one run in its panel: the line up to the current frame and a dot.

    Attributes
    ----------
    ax : matplotlib Axes
        The panel (its data limits must be final before :meth:`resolve`).
    y : ndarray, shape (m,)
        The output at every frame time, in the panel's unit.
    color : str
        Line colour.
    """

    ax: Any
    y: np.ndarray
    color: str
    _px: np.ndarray | None = None
    _fill: tuple[int, int, int] = (0, 0, 0)

    def resolve(self, times: np.ndarray, height: int) -> None:
        """Pixel coordinates (m, 2) of every frame's point, once the axes are laid out."""
        xy = self.ax.transData.transform(np.column_stack([times, self.y]))
        xy[:, 1] = height - xy[:, 1]
        self._px = xy
        self._fill = rgb255(self.color)

    def draw(self, draw: Any, i: int, width: int) -> None:
        """Draw the trace from the first frame to frame ``i`` and the dot at frame ``i``."""
        if self._px is None:
            raise RuntimeError("Trace.draw: call resolve() first (after the figure is drawn).")
        if i > 0:
            draw.line(self._px[: i + 1].ravel().tolist(), fill=self._fill, width=width)
        x, y = self._px[i]
        r = width + 1.5
        draw.ellipse((x - r, y - r, x + r, y + r), fill=self._fill)
