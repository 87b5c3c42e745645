"""``TokenEnv``'s ``rgb_array`` frames, drawn with matplotlib (imported only to render)."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

#: Colours of the task states (the replay page's).
_STATUS = {"pending": "#cccccc", "open": "#1f77b4", "claimed": "#ff7f0e", "completed": "#2ca02c", "missed": "#d62728"}

#: The frame's size in pixels.
FRAME_PIXELS = (480, 480)


def rgb_array(frame: dict[str, Any]) -> npt.NDArray[np.uint8]:
    """The frame of ``EnvCore.frame()``: an ``(height, width, 3)`` uint8 array."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:
        raise ImportError("TokenEnv.render needs matplotlib: pip install matplotlib") from e
    w, h = frame["world"]
    dpi = 80
    fig = Figure(figsize=(FRAME_PIXELS[0] / dpi, FRAME_PIXELS[1] / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_axis_off()
    if frame["tasks"]:
        xy = np.asarray(frame["tasks"], dtype=float)
        ax.scatter(xy[:, 0], xy[:, 1], s=12, marker="s", c=[_STATUS[s] for s in frame["status"]])
    if frame["robots"]:
        xy = np.asarray(frame["robots"], dtype=float)
        colours = ["#000000" if alive else "#999999" for alive in frame["alive"]]
        ax.scatter(xy[:, 0], xy[:, 1], s=30, marker="o", c=colours)
        if frame["holder"] is not None:
            hx, hy = xy[frame["holder"]]
            ax.scatter([hx], [hy], s=140, facecolors="none", edgecolors="#e377c2", linewidths=2)
    ax.text(4, h - 4, f"tick {frame['tick']}", va="top", fontsize=9)
    canvas.draw()  # type: ignore[no-untyped-call]
    rgba = np.asarray(canvas.buffer_rgba(), dtype=np.uint8)  # type: ignore[no-untyped-call]
    return rgba[:, :, :3].copy()
