"""Frame writers: an animated GIF streamed with Pillow, an MP4 through imageio-ffmpeg.

The GIF writer keeps one frame in memory: a global palette is fixed once from a few sample
frames (:func:`palette_from`), each frame is mapped to it without dithering, and only the
rectangle that changed since the previous frame is encoded (Pillow's ``GifImagePlugin.getheader``
and ``getdata``). Frame delays are whole centiseconds (the GIF unit); they are rounded so that
their running sum follows ``k / fps`` (e.g. 30 fps alternates 30 and 40 ms).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from telecrane.errors import ConfigError

__all__ = ["MP4_HINT", "SUFFIXES", "gif_delays_ms", "palette_from", "write_gif", "write_mp4"]

#: Output formats by file suffix.
SUFFIXES: tuple[str, ...] = (".gif", ".mp4")
#: The one line printed when an MP4 is asked for without imageio-ffmpeg.
MP4_HINT = (
    "MP4 output needs imageio-ffmpeg, which is not installed: `pip install 'telecrane[anim]'` "
    "(or `pip install imageio-ffmpeg`), or write a .gif instead."
)


def gif_delays_ms(n: int, fps: float) -> list[int]:
    """Delays [ms] of ``n`` frames at ``fps``: multiples of 10 ms whose sums track k / fps."""
    edges = np.round(np.arange(n + 1) * (100.0 / fps)).astype(int) * 10
    return [max(int(d), 10) for d in np.diff(edges)]


def palette_from(samples: Sequence[np.ndarray], colors: int = 255):
    """A ``P`` image carrying an adaptive palette of the sample frames (stacked vertically)."""
    from PIL import Image

    mosaic = Image.fromarray(np.vstack([np.asarray(s, dtype=np.uint8)[..., :3] for s in samples]))
    return mosaic.quantize(colors=colors, method=Image.Quantize.MEDIANCUT)


def _changed_box(prev: np.ndarray, cur: np.ndarray) -> tuple[int, int, int, int] | None:
    """Bounding box (x0, y0, x1, y1) of the pixels that differ, or None when none does."""
    diff = prev != cur
    rows = np.flatnonzero(diff.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(diff.any(axis=0))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def write_gif(
    frames: Iterable[np.ndarray], path: str | Path, fps: float, n_frames: int, palette
) -> int:
    """Stream RGB frames (h, w, 3) uint8 into an endlessly looping GIF; return frames written.

    Parameters
    ----------
    frames : iterable of ndarray
        The frames, all of one size.
    path : path
        The ``.gif`` file (overwritten).
    fps : float
        Frames per second (delays rounded to centiseconds, see the module docstring).
    n_frames : int
        How many frames ``frames`` yields (for the delays).
    palette : PIL.Image.Image
        A ``P`` image whose palette every frame is mapped to (:func:`palette_from`).
    """
    from PIL import GifImagePlugin, Image

    delays = gif_delays_ms(n_frames, fps)
    count = 0
    prev: np.ndarray | None = None
    pending: tuple[Image.Image, tuple[int, int]] | None = None
    held = 0
    with open(path, "wb") as fh:
        for rgb in frames:
            src = rgb if isinstance(rgb, Image.Image) else Image.fromarray(np.asarray(rgb))
            img = src.quantize(palette=palette, dither=Image.Dither.NONE)
            idx = np.asarray(img)
            if prev is None:
                header, _ = GifImagePlugin.getheader(img, None, {"loop": 0, "optimize": False})
                fh.write(b"".join(header))
                pending, held = (img, (0, 0)), delays[0]
            else:
                box = _changed_box(prev, idx)
                if box is None:  # identical frame: lengthen the previous one instead
                    held += delays[min(count, len(delays) - 1)]
                    count += 1
                    continue
                _emit(fh, pending, held)
                pending, held = (img.crop(box), box[:2]), delays[min(count, len(delays) - 1)]
            prev = idx
            count += 1
        if pending is not None:
            _emit(fh, pending, held)
        fh.write(b";")
    if count == 0:
        raise ConfigError("write_gif: no frames to write (the time window holds no frame).")
    return count


def _emit(fh, pending, delay_ms: int) -> None:
    from PIL import GifImagePlugin

    img, offset = pending
    for chunk in GifImagePlugin.getdata(img, offset=offset, duration=delay_ms, disposal=1):
        fh.write(chunk)


def mp4_available() -> bool:
    """True when imageio-ffmpeg (the ``anim`` extra) can be imported."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def write_mp4(
    frames: Iterable[np.ndarray], path: str | Path, fps: float, size: tuple[int, int]
) -> int:
    """Stream RGB frames into an H.264 MP4 (yuv420p, plays everywhere); return frames written.

    Raises
    ------
    ConfigError
        When imageio-ffmpeg is missing (:data:`MP4_HINT`).
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ConfigError(MP4_HINT) from None
    w, h = (size[0] // 2) * 2, (size[1] // 2) * 2  # yuv420p needs even sides: drop a row/column
    writer = imageio_ffmpeg.write_frames(
        str(path), (w, h), fps=float(fps), codec="libx264", pix_fmt_out="yuv420p", quality=7,
        macro_block_size=1, ffmpeg_log_level="error",
    )  # fmt: skip
    writer.send(None)
    count = 0
    try:
        for rgb in frames:
            writer.send(np.ascontiguousarray(np.asarray(rgb)[:h, :w, :3]))
            count += 1
    finally:
        writer.close()
    return count
