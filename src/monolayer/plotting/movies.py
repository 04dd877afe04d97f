"""Movies of a run: frames (arrays, figures, image files or callables) to mp4 or GIF.

``write_movie`` encodes H.264 mp4 through ``imageio-ffmpeg``'s bundled ffmpeg. When ffmpeg
is unavailable (or fails, or ``force_gif=True``) it writes an animated GIF next to the
requested path instead (Pillow, always installed with Matplotlib) and says so with a
:class:`MovieFallbackWarning`. The file appears atomically
(:func:`monolayer.io.atomic.atomic_path`: temp file, then rename).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.io.atomic import atomic_path

__all__ = ["MovieFallbackWarning", "ffmpeg_available", "render_frame", "write_movie"]

Frame = Any  # ndarray (H, W, 3|4), matplotlib Figure, image path, or a callable returning one


class MovieFallbackWarning(UserWarning):
    """An mp4 was requested but a GIF was written (the message says why)."""


def ffmpeg_available() -> bool:
    """Whether imageio-ffmpeg can provide an ffmpeg executable."""
    try:
        import imageio_ffmpeg

        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:  # noqa: BLE001 - any failure means "not available"
        return False
    return bool(exe) and Path(exe).is_file()


def render_frame(frame: Frame, dpi: float = 100.0) -> NDArray[np.uint8]:
    """One frame as an ``(H, W, 3)`` ``uint8`` RGB array.

    Parameters
    ----------
    frame : ndarray, matplotlib Figure, str or Path, or callable
        An RGB(A) array (floats in [0, 1] or uint8), a figure (rendered with Agg at
        ``dpi``), an image file, or a zero-argument callable returning one of these.
    dpi : float
        Resolution of rendered figures.
    """
    if callable(frame) and not hasattr(frame, "savefig"):
        frame = frame()
    if hasattr(frame, "savefig"):  # a matplotlib Figure
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        canvas = FigureCanvasAgg(frame)
        frame.set_dpi(dpi)
        canvas.draw()
        arr = np.asarray(canvas.buffer_rgba())
    elif isinstance(frame, str | Path):
        import imageio.v3 as iio

        arr = np.asarray(iio.imread(frame))
    else:
        arr = np.asarray(frame)
    if arr.ndim == 2:
        arr = np.repeat(arr[:, :, None], 3, axis=2)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4):
        raise ValueError(f"a frame must be (H, W, 3) or (H, W, 4), got shape {arr.shape}")
    if arr.dtype != np.uint8:
        arr = np.clip(np.round(np.asarray(arr, float) * 255.0), 0, 255).astype(np.uint8)
    return np.ascontiguousarray(arr[:, :, :3])


def _pad(arr: NDArray[np.uint8], shape: tuple[int, int]) -> NDArray[np.uint8]:
    """Pad with white to ``shape`` (frames of one movie must have one size)."""
    h, w = arr.shape[:2]
    if (h, w) == shape:
        return arr
    if h > shape[0] or w > shape[1]:
        arr = arr[: shape[0], : shape[1]]
        h, w = arr.shape[:2]
    out = np.full((*shape, 3), 255, dtype=np.uint8)
    out[:h, :w] = arr
    return out


def write_movie(
    frames: Iterable[Frame] | Iterable[Callable[[], Frame]],
    path: str | Path,
    fps: float = 10.0,
    force_gif: bool = False,
    dpi: float = 100.0,
) -> Path:
    """Encode ``frames`` as an mp4 at ``path``, or a GIF if ffmpeg is unavailable.

    Parameters
    ----------
    frames : iterable
        Frames (see :func:`render_frame`); callables are rendered one at a time, so a long
        movie never holds all its figures in memory (the GIF path holds the arrays). If
        ffmpeg fails part way, a sequence is encoded again from its start as a GIF; an
        iterator continues with its remaining frames.
    path : str or Path
        Output file; ``.gif`` writes a GIF directly, any other suffix an mp4.
    fps : float
        Frames per second.
    force_gif : bool
        Skip ffmpeg and write the GIF fallback (``path`` with suffix ``.gif``).
    dpi : float
        Resolution of rendered figures.

    Returns
    -------
    Path
        The file written (``path``, or ``path.with_suffix(".gif")`` after a fallback).

    Raises
    ------
    ValueError
        If there are no frames.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    it = iter(frames)
    try:
        first = render_frame(next(it), dpi)
    except StopIteration:
        raise ValueError("a movie needs at least one frame") from None
    if path.suffix.lower() == ".gif":
        return _write_gif(first, it, path, fps, dpi)
    reason = "force_gif=True" if force_gif else None
    if reason is None and not ffmpeg_available():
        reason = "ffmpeg (imageio-ffmpeg) is not available"
    if reason is None:
        try:
            return _write_mp4(first, it, path, fps, dpi)
        except (OSError, RuntimeError) as exc:
            reason = f"ffmpeg failed: {exc}"
            if isinstance(frames, Sequence):  # start again; an iterator goes on where it was
                it = iter(frames[1:])
    gif = path.with_suffix(".gif")
    warnings.warn(
        f"wrote {gif.name} instead of {path.name}: {reason}", MovieFallbackWarning, stacklevel=2
    )
    return _write_gif(first, it, gif, fps, dpi)


def _write_mp4(
    first: NDArray[np.uint8], rest: Iterable[Frame], path: Path, fps: float, dpi: float
) -> Path:
    import imageio.v2 as iio2

    h, w = first.shape[:2]
    shape = (h + h % 2, w + w % 2)  # yuv420p needs even sizes
    with atomic_path(path, ".mp4") as tmp:
        writer = iio2.get_writer(
            tmp,
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            macro_block_size=1,
            quality=7,
            ffmpeg_log_level="error",
        )
        try:
            writer.append_data(_pad(first, shape))
            for frame in rest:
                writer.append_data(_pad(render_frame(frame, dpi), shape))
        finally:
            writer.close()
    return path


def _write_gif(
    first: NDArray[np.uint8], rest: Iterable[Frame], path: Path, fps: float, dpi: float
) -> Path:
    import imageio.v3 as iio

    shape = first.shape[:2]
    arrays = [first] + [_pad(render_frame(f, dpi), shape) for f in rest]
    with atomic_path(path, ".gif") as tmp:
        iio.imwrite(tmp, np.stack(arrays), extension=".gif", duration=1000.0 / fps, loop=0)
    return path
