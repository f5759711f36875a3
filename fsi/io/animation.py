"""An animation of a finished run from its snapshots: a GIF always, an MP4 when an encoder is
present (an ``ffmpeg`` on the PATH, or the one the ``imageio-ffmpeg`` package ships: the
``video`` extra).

Each frame is one snapshot drawn by :class:`fsi.io.render.View` (the simulated time is in its
title); at most ``max_frames`` snapshots, evenly spaced, so a long run stays a file a user can
mail (a few MB). The frame rate plays one snapshot interval in ``1 / fps`` seconds, ``fps``
from the snapshot interval (real time where it can), within 4 to 12 frames a second.
"""

from __future__ import annotations

import logging
import shutil
import subprocess
from pathlib import Path

import numpy as np

from fsi.io.atomic import atomic_path

log = logging.getLogger(__name__)

#: GIF colours a frame (with the white background and one colour map, 128 are indistinguishable
#: from 256 and the file is smaller)
GIF_COLOURS = 128


def frame_indices(n: int, max_frames: int) -> list[int]:
    """At most ``max_frames`` of ``n`` snapshots, evenly spaced, the first and last included."""
    if n <= max_frames:
        return list(range(n))
    return sorted({int(round(x)) for x in np.linspace(0, n - 1, max_frames)})


def frame_rate(times: np.ndarray) -> float:
    """Real time (one snapshot interval a frame) clipped to 4-12 frames a second."""
    if len(times) < 2:
        return 4.0
    interval = float(np.median(np.diff(times)))
    return float(np.clip(1.0 / max(interval, 1e-12), 4.0, 12.0))


def ffmpeg() -> str | None:
    """The path of an ffmpeg executable, or None."""
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def write_gif(path: Path, frames: list[np.ndarray], fps: float) -> Path:
    """RGB frames (H, W, 3) as a looping GIF (Pillow) with one palette of ``GIF_COLOURS``
    (octree, from the first, middle and last frames; no dithering: smaller files, no flicker)."""
    from PIL import Image

    sample = np.concatenate([frames[0], frames[len(frames) // 2], frames[-1]])
    palette = Image.fromarray(sample).quantize(GIF_COLOURS, method=Image.Quantize.FASTOCTREE)
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
    ]
    with atomic_path(path) as tmp:
        images[0].save(
            tmp,
            format="gif",
            save_all=True,
            append_images=images[1:],
            duration=int(round(1000.0 / fps)),
            loop=0,
        )
    return Path(path)


def write_mp4(path: Path, frames: list[np.ndarray], fps: float, exe: str) -> Path:
    """RGB frames as H.264 (yuv420p, which every player reads), piped to ffmpeg."""
    h, w = frames[0].shape[:2]
    with atomic_path(path) as tmp:
        cmd = [
            exe, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
            "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-",
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
            "-f", "mp4", str(tmp),
        ]  # fmt: skip
        data = b"".join(np.ascontiguousarray(f, dtype=np.uint8).tobytes() for f in frames)
        done = subprocess.run(cmd, input=data, capture_output=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"ffmpeg failed: {done.stderr.decode(errors='replace')[-400:]}")
    return Path(path)


def animate(
    view,
    gif: Path,
    *,
    mp4: bool = True,
) -> dict:
    """Draw every snapshot ``view`` holds and write ``gif`` (and ``gif`` with ``.mp4`` when an
    encoder is present and ``mp4``). Returns {"gif", "mp4" (or None), "frames", "fps"}."""
    frames = [view.image(k) for k in view.frames]
    fps = frame_rate(view.run.times[view.frames])
    result = {"gif": write_gif(gif, frames, fps), "mp4": None, "frames": len(frames), "fps": fps}
    exe = ffmpeg() if mp4 else None
    if exe:
        try:
            result["mp4"] = write_mp4(Path(gif).with_suffix(".mp4"), frames, fps, exe)
        except RuntimeError as err:  # the GIF is there; say why the MP4 is not
            log.warning("no MP4: %s", err)
    return result
