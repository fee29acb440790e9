"""A drawing of a crane with its base axes, its screw axes and the positive sense of each joint.

Two orthographic views of the crane at its home pose ``q = 0``: from the side (looking along
+y: x to the right, z up) and from above (looking down -z: x to the right, y up). Each screw
axis ``w_i`` through ``p_i`` is drawn as a dash-dot line where it lies in the view's plane, and
as a circled dot (pointing at the reader) or cross (pointing away) where it points out of the
view. An arc with an arrowhead around ``p_i`` shows where a positive ``q_i`` turns the links
after joint ``i``: it is the path of a point rotated about ``w_i`` by a positive angle, so it
follows the right-hand rule about ``w_i`` whatever the crane. It is drawn in the view in which
the axis points most nearly out of the page.

Regenerate the figure of ``docs/kinematics.md`` with::

    python -m antiswing.outputs.crane_figure docs/crane-axes.png

matplotlib is imported inside the functions. The drawing is our own: matplotlib has no
kinematic-diagram helper, and a robotics plotting library (e.g. the Robotics Toolbox's) would be
a heavy dependency for one figure and draws no rotation senses.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.models.cranes import PRESETS, get_crane
from antiswing.models.kinematics import Crane, crane_points

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["VIEWS", "View", "crane_axes_figure", "main", "rotation_arc"]

FloatArray = NDArray[np.float64]


class View(NamedTuple):
    """An orthographic view: the world directions of the page's right and up, and its title."""

    title: str
    right: tuple[float, float, float]
    up: tuple[float, float, float]

    @property
    def out_of_page(self) -> FloatArray:
        """The world direction pointing from the page at the reader (``right x up``)."""
        return np.cross(self.right, self.up)

    def project(self, pts: FloatArray) -> FloatArray:
        """Page coordinates (right, up) of world points, shape (..., 2)."""
        return np.stack([pts @ np.asarray(self.right), pts @ np.asarray(self.up)], axis=-1)


#: The two views of the figure: side (from -y, looking along +y) and top (from +z).
VIEWS = (
    View("side view (from -y): x to the right, z up", (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    View("top view (from +z): x to the right, y up", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
)

_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")


def rotation_arc(
    w: FloatArray, p: FloatArray, start: FloatArray, sweep: float = 1.5 * math.pi, n: int = 60
) -> FloatArray:
    """Points of ``start`` rotated about the axis ``w`` through ``p`` by ``0..sweep`` rad.

    Rodrigues' formula; the angle grows with the right-hand rule about ``w``, so the arc runs in
    the sense of a positive joint angle. Shape (n, 3), m.
    """
    k = np.asarray(w, dtype=float) / float(np.linalg.norm(w))
    v = np.asarray(start, dtype=float) - p
    phi = np.linspace(0.0, sweep, n)[:, None]
    rot = (
        v * np.cos(phi)
        + np.cross(k, v) * np.sin(phi)
        + np.outer(np.ones(n), k) * (k @ v) * (1 - np.cos(phi))
    )
    return np.asarray(p + rot)


def _perpendicular(w: FloatArray, view: View) -> FloatArray:
    """A unit vector perpendicular to ``w``, as much as possible in the view's plane."""
    for d in (np.asarray(view.up), np.asarray(view.right)):
        u = d - w * (w @ d)
        if np.linalg.norm(u) > 1e-6:
            return np.asarray(u / np.linalg.norm(u))
    raise AssertionError("a view's right and up span its plane")


def _xy(a: FloatArray) -> tuple[float, float]:
    return float(a[0]), float(a[1])


def _draw(ax: Axes, crane: Crane, view: View, size: float) -> None:
    pts = crane_points(crane, np.zeros(crane.n_joints))
    P = view.project(pts)
    ax.plot(P[:, 0], P[:, 1], "-", color="#ff7f0e", lw=5, solid_capstyle="round", zorder=2)
    ax.plot(P[:-1, 0], P[:-1, 1], "o", color="#333", ms=6, zorder=3)
    ax.plot(P[-1, 0], P[-1, 1], "s", color="#333", ms=6, zorder=3)
    ax.annotate("TCP", _xy(P[-1]), xytext=(6, -12), textcoords="offset points", fontsize=8)
    # base frame at the origin
    o = view.project(np.zeros(3))
    for axis, name in zip(np.eye(3), "xyz", strict=True):
        d = view.project(axis)
        if np.linalg.norm(d) < 1e-9:
            sym = "\u2299" if float(axis @ view.out_of_page) > 0 else "\u2297"
            ax.annotate(f"{sym} {name}", _xy(o), xytext=(-34, -18), textcoords="offset points")
            continue
        tip = o + 0.22 * size * d
        ax.annotate("", _xy(tip), _xy(o), arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.2})
        ax.annotate(name, _xy(tip), xytext=(3, 3), textcoords="offset points", fontsize=9)
    n_out = view.out_of_page
    r = 0.09 * size
    drawn: list[FloatArray] = []
    for i in range(crane.n_joints):
        w = np.asarray(crane.Slist[:3, i], dtype=float)
        p = np.asarray(crane.link_points[i], dtype=float)
        color = _COLORS[i % len(_COLORS)]
        name = f"q{i + 1} {crane.joint_names[i]}"
        along = float(w @ n_out)
        pp = view.project(p)
        if abs(along) < 0.99:  # the axis lies (partly) in the page: draw it as a line
            d = view.project(w)
            a, b = pp - 0.35 * size * d, pp + 0.35 * size * d
            ax.plot([a[0], b[0]], [a[1], b[1]], "-.", color=color, lw=1.2, zorder=1)
            arrow = {"arrowstyle": "-|>", "color": color}
            ax.annotate("", _xy(b), _xy(pp + 0.25 * size * d), arrowprops=arrow)
            # axes on one line (the paper's boom and jib seen from above): labels side by side
            k = sum(1 for c in drawn if np.allclose(c, (*pp, *d), atol=1e-9))
            drawn.append(np.array([*pp, *d]))
            ax.annotate(
                f"w{i + 1}", _xy(b), xytext=(3 + 18 * k, 0), textcoords="offset points", color=color
            )
        else:  # it points at the reader or away
            sym = "\u2299" if along > 0 else "\u2297"
            ax.annotate(sym, _xy(pp), ha="center", va="center", fontsize=15, color=color, zorder=4)
        if abs(along) < 0.5:
            continue  # the rotation sense shows in the view where the axis is out of the page
        start = p + r * _perpendicular(w, view)
        arc = view.project(rotation_arc(w, p, start))
        ax.plot(arc[:-3, 0], arc[:-3, 1], "-", color=color, lw=1.6, zorder=4)
        ax.annotate(
            "",
            _xy(arc[-1]),
            _xy(arc[-4]),
            arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.6},
        )
        ax.annotate(
            f"{name} > 0",
            _xy(arc[0]),
            xytext=(8, 4),
            textcoords="offset points",
            color=color,
            fontsize=9,
        )
    ax.set_title(view.title, fontsize=10)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("m")


def crane_axes_figure(crane: Crane) -> Figure:
    """The crane at ``q = 0`` in a side and a top view, with its axes and rotation senses.

    Parameters
    ----------
    crane : Crane

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    pts = crane_points(crane, np.zeros(crane.n_joints))
    size = float(np.ptp(np.vstack([pts, np.zeros((1, 3))]), axis=0).max()) or 1.0
    fig = Figure(figsize=(11.0, 5.2), layout="constrained")
    for k, view in enumerate(VIEWS, start=1):
        ax = fig.add_subplot(1, 2, k)
        _draw(ax, crane, view, size)
        P = view.project(np.vstack([pts, np.zeros((1, 3))]))
        lo, hi = P.min(axis=0) - 0.45 * size, P.max(axis=0) + 0.45 * size
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    fig.suptitle(
        f"crane {crane.name} at q = 0: screw axes w_i (dash-dot; \u2299 towards the reader, "
        "\u2297 away) and the sense of a positive joint angle (arcs, right-hand rule)",
        fontsize=10,
    )
    return fig


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m antiswing.outputs.crane_figure OUT.png [--crane NAME]``: write the figure."""
    from antiswing.outputs.export import atomic_write, figure_png

    parser = argparse.ArgumentParser(
        prog="python -m antiswing.outputs.crane_figure", description=__doc__.splitlines()[0]
    )
    parser.add_argument("out", type=Path, help="PNG file to write, e.g. docs/crane-axes.png")
    parser.add_argument("--crane", default="paper", help=f"preset: {', '.join(sorted(PRESETS))}")
    args = parser.parse_args(argv)
    try:
        crane = get_crane(args.crane)
        atomic_write(args.out, figure_png(crane_axes_figure(crane)))
    except (AntiswingError, OSError) as e:
        print(f"crane_figure: error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
