"""Block diagrams of the thesis (Fig. 3.1, 3.2, 4.3, 5.11, 7.1 ...) drawn with matplotlib.

A diagram is declared, not drawn by hand: named nodes (:class:`Block`, :class:`Sum`,
:class:`Point`) at positions in a free coordinate plane (one unit ~ one block width), and
:class:`Arrow` links between them, optionally through corner points (``via``), with a signal
label and, into a summing junction, a sign. :func:`block_diagram` draws them, clipping every
arrow at the block or circle it leaves and enters, and sizes the figure to the drawing so a
diagram stays readable at book width.

Example: a two-degree-of-freedom QFT loop (thesis Fig. 5.11 and 7.1) with a prefilter F,
controller G, plant P, output disturbance d and sensor noise n::

    from npqft.plot import Arrow, Block, Point, Sum, block_diagram
    nodes = {"r": Point((0, 0)), "F": Block("$F(s)$", (1.2, 0)), "e": Sum((2.4, 0)),
             "G": Block("$G(s)$", (3.6, 0)), "P": Block("$P(s)$", (5.0, 0)),
             "s": Sum((6.2, 0)), "d": Point((6.2, 1.0)), "b": Point((7.1, 0), dot=True),
             "y": Point((8.0, 0)), "m": Sum((7.1, -1.2)), "n": Point((8.0, -1.2))}
    links = [("r", "F", "$r$"), Arrow("F", "e", sign="+"), ("e", "G", "$e$"),
             ("G", "P", "$u$"), Arrow("P", "s", sign="+"), Arrow("d", "s", "$d$", sign="+"),
             Arrow("s", "b", head=False), ("b", "y", "$y$"), Arrow("b", "m", sign="+"),
             Arrow("n", "m", "$n$", sign="+"), Arrow("m", "e", via=[(2.4, -1.2)], sign="-")]
    fig, ax = block_diagram(nodes, links)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._style import new_figure

__all__ = ["Block", "Sum", "Point", "Arrow", "block_diagram"]

#: Inches per diagram unit, and the widest figure (book text width) in inches.
_INCH_PER_UNIT = 0.78
_MAX_WIDTH_IN = 6.4


def _xy(at: Any, what: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in at)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be an (x, y) pair of numbers, got {at!r}") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise ValueError(f"{what} must be finite, got {at!r}")
    return x, y


@dataclass(frozen=True)
class Block:
    """A rectangular block: a transfer function, a plant, an inertia.

    Parameters
    ----------
    label : str
        Text inside, TeX allowed (``"$G(s)$"``); newlines for several lines.
    at : (float, float)
        Centre, in diagram units.
    width, height : float
        Size in diagram units (a unit is about 0.8 inch at book width).
    fill : str
        Face colour.
    """

    label: str
    at: tuple[float, float]
    width: float = 0.9
    height: float = 0.6
    fill: str = "#eef3fa"

    def boundary(self, centre: np.ndarray, toward: np.ndarray) -> np.ndarray:
        """Where the ray from the centre toward ``toward`` leaves the rectangle."""
        d = toward - centre
        if not np.any(d):
            return centre
        sx = self.width / 2 / abs(d[0]) if d[0] else np.inf
        sy = self.height / 2 / abs(d[1]) if d[1] else np.inf
        return centre + d * min(sx, sy, 1.0)


@dataclass(frozen=True)
class Sum:
    """A summing junction (a circle); the signs sit on the arrows entering it.

    Parameters
    ----------
    at : (float, float)
        Centre, in diagram units.
    radius : float
        Circle radius in diagram units.
    """

    at: tuple[float, float]
    radius: float = 0.16

    def boundary(self, centre: np.ndarray, toward: np.ndarray) -> np.ndarray:
        """Where the ray from the centre toward ``toward`` crosses the circle."""
        d = toward - centre
        n = float(np.hypot(*d))
        return centre if n == 0 else centre + d / n * min(self.radius, n)


@dataclass(frozen=True)
class Point:
    """A point where a signal starts, ends, turns or branches.

    Parameters
    ----------
    at : (float, float)
        Position, in diagram units.
    dot : bool
        Draw a filled dot (a branch point, where one signal feeds two arrows).
    label : str, optional
        Text next to the point (e.g. an input or output name), placed by ``label_side``.
    label_side : {"left", "right", "above", "below"}
        Side of the point for ``label``.
    """

    at: tuple[float, float]
    dot: bool = False
    label: str | None = None
    label_side: str = "right"

    def boundary(self, centre: np.ndarray, toward: np.ndarray) -> np.ndarray:
        """A point has no extent: arrows start and end on it."""
        return centre


@dataclass(frozen=True)
class Arrow:
    """A signal (or mechanical link) from one node to another.

    Parameters
    ----------
    src, dst : str
        Names of the nodes it leaves and enters.
    label : str, optional
        Signal name written beside the first segment (or segment ``label_at``), TeX allowed.
    via : sequence of (float, float)
        Corner points between ``src`` and ``dst`` (e.g. the feedback path under the loop).
    sign : {"+", "-"}, optional
        Sign of this input of a :class:`Sum` ``dst``, written beside the arrow head.
    head : bool
        False for a plain line (a signal running to a branch point).
    style : {"signal", "spring", "line"}
        ``"spring"`` draws a zig-zag (compliance between two inertias), ``"line"`` a plain
        rigid link; both without head.
    label_at : int
        Index of the segment the label goes beside.
    label_side : {"auto", "above", "below", "left", "right"}
        ``"auto"``: above a horizontal segment, right of a vertical one.
    """

    src: str
    dst: str
    label: str | None = None
    via: Sequence[tuple[float, float]] = field(default_factory=tuple)
    sign: str | None = None
    head: bool = True
    style: str = "signal"
    label_at: int = 0
    label_side: str = "auto"


_SIDES = {"above": (0, 1), "below": (0, -1), "left": (-1, 0), "right": (1, 0)}


def _as_arrow(link: Any, i: int) -> Arrow:
    if isinstance(link, Arrow):
        return link
    if isinstance(link, (tuple, list)) and len(link) in (2, 3):
        return Arrow(*link)
    raise ValueError(
        f"links[{i}] must be an Arrow or a (src, dst) / (src, dst, label) tuple, got {link!r}"
    )


def _check(nodes: Mapping[str, Any], arrows: list[Arrow]) -> None:
    if not isinstance(nodes, Mapping) or not nodes:
        raise ValueError("nodes must be a non-empty mapping name -> Block, Sum or Point")
    for name, node in nodes.items():
        if not isinstance(node, (Block, Sum, Point)):
            raise ValueError(f"nodes[{name!r}] must be a Block, Sum or Point, got {node!r}")
        _xy(node.at, f"nodes[{name!r}].at")
    for i, a in enumerate(arrows):
        for end in (a.src, a.dst):
            if end not in nodes:
                raise ValueError(f"links[{i}] names node {end!r}, not one of {sorted(nodes)}")
        if a.sign not in (None, "+", "-"):
            raise ValueError(f"links[{i}].sign must be '+', '-' or None, got {a.sign!r}")
        if a.sign is not None and not isinstance(nodes[a.dst], Sum):
            raise ValueError(f"links[{i}] has a sign but enters {a.dst!r}, which is not a Sum")
        if a.style not in ("signal", "spring", "line"):
            raise ValueError(f"links[{i}].style must be signal, spring or line, got {a.style!r}")
        if a.label_side != "auto" and a.label_side not in _SIDES:
            raise ValueError(f"links[{i}].label_side must be auto or one of {sorted(_SIDES)}")


def _path(a: Arrow, nodes: Mapping[str, Any]) -> np.ndarray:
    """The arrow's corner points, first and last clipped at the nodes' outlines."""
    pts = [np.array(_xy(nodes[a.src].at, "at"))]
    pts += [np.array(_xy(v, f"via point of {a.src}->{a.dst}")) for v in a.via]
    pts.append(np.array(_xy(nodes[a.dst].at, "at")))
    pts[0] = nodes[a.src].boundary(pts[0], pts[1])
    pts[-1] = nodes[a.dst].boundary(pts[-1], pts[-2])
    return np.array(pts)


def _zigzag(p0: np.ndarray, p1: np.ndarray, n: int = 6, amp: float = 0.09) -> np.ndarray:
    d = p1 - p0
    length = float(np.hypot(*d))
    if length == 0:
        return np.array([p0, p1])
    u, nrm = d / length, np.array([-d[1], d[0]]) / length
    lead = 0.2 * length
    s = np.linspace(lead, length - lead, 2 * n + 1)
    off = np.zeros_like(s)
    off[1:-1:2], off[2:-1:2] = amp, -amp
    mid = [p0 + u * si + nrm * oi for si, oi in zip(s, off, strict=True)]
    return np.array([p0, *mid, p1])


def _label_offset(seg: np.ndarray, side: str, pad: float) -> tuple[np.ndarray, str, str]:
    d = seg[1] - seg[0]
    if side == "auto":
        side = "above" if abs(d[0]) >= abs(d[1]) else "right"
    ha = {"left": "right", "right": "left"}.get(side, "center")
    va = {"above": "bottom", "below": "top"}.get(side, "center")
    return np.array(_SIDES[side], float) * pad, ha, va


def _draw_arrow(ax, a: Arrow, nodes: Mapping[str, Any], fontsize: float) -> None:
    from matplotlib.patches import FancyArrowPatch

    pts = _path(a, nodes)
    kw = {"color": "black", "lw": 1.2}
    if a.style == "spring":
        zz = _zigzag(pts[-2], pts[-1])
        ax.plot(*np.vstack([pts[:-1], zz[1:]]).T, **kw)
    elif a.head and a.style == "signal":
        if len(pts) > 2:
            ax.plot(*pts[:-1].T, **kw)
        ax.add_patch(
            FancyArrowPatch(
                tuple(pts[-2]),
                tuple(pts[-1]),
                arrowstyle="-|>",
                mutation_scale=11,
                shrinkA=0,
                shrinkB=0,
                **kw,
            )
        )
    else:
        ax.plot(*pts.T, **kw)
    if a.label:
        k = min(max(a.label_at, 0), len(pts) - 2)
        seg = pts[k : k + 2]
        off, ha, va = _label_offset(seg, a.label_side, 0.06)
        if a.style == "spring":
            off = off * 2.2
        ax.text(*(seg.mean(axis=0) + off), a.label, ha=ha, va=va, fontsize=fontsize)
    if a.sign:
        r = nodes[a.dst].radius
        d = pts[-1] - pts[-2]
        d = d / np.hypot(*d)
        left = np.array([-d[1], d[0]])
        pos = pts[-1] - d * 0.55 * r + left * 0.95 * r
        sign = "$-$" if a.sign == "-" else "$+$"
        ax.text(*pos, sign, ha="center", va="center", fontsize=fontsize)


def _draw_node(ax, node: Any, fontsize: float) -> None:
    from matplotlib.patches import Circle, Rectangle

    x, y = _xy(node.at, "at")
    if isinstance(node, Block):
        ax.add_patch(
            Rectangle(
                (x - node.width / 2, y - node.height / 2),
                node.width,
                node.height,
                facecolor=node.fill,
                edgecolor="black",
                lw=1.2,
                zorder=2,
            )
        )
        ax.text(x, y, node.label, ha="center", va="center", fontsize=fontsize + 1, zorder=3)
    elif isinstance(node, Sum):
        ax.add_patch(Circle((x, y), node.radius, facecolor="white", edgecolor="black", lw=1.2))
    else:
        if node.dot:
            ax.plot([x], [y], "o", color="black", ms=4)
        if node.label:
            off, ha, va = _label_offset(np.array([[0, 0], [1, 0]]), node.label_side, 0.08)
            ax.text(x + off[0], y + off[1], node.label, ha=ha, va=va, fontsize=fontsize)


def _extent(nodes: Mapping[str, Any], arrows: list[Arrow]) -> tuple[float, ...]:
    xs, ys = [], []
    for node in nodes.values():
        x, y = _xy(node.at, "at")
        hw = getattr(node, "width", 2 * getattr(node, "radius", 0.0)) / 2
        hh = getattr(node, "height", 2 * getattr(node, "radius", 0.0)) / 2
        xs += [x - hw, x + hw]
        ys += [y - hh, y + hh]
    for a in arrows:
        for v in a.via:
            xs.append(float(v[0]))
            ys.append(float(v[1]))
    return min(xs), max(xs), min(ys), max(ys)


def block_diagram(
    nodes: Mapping[str, Block | Sum | Point],
    links: Sequence[Arrow | tuple],
    *,
    ax: Any = None,
    title: str | None = None,
    fontsize: float = 10.0,
    margin: float = 0.35,
):
    """Draw a block diagram declared as named nodes and the arrows between them.

    Parameters
    ----------
    nodes : mapping of str to Block, Sum or Point
        Every element of the diagram by name, each with its position ``at`` (diagram units,
        x to the right, y up; about 0.8 inch per unit at book width).
    links : sequence of Arrow or tuple
        The signals: :class:`Arrow` or the short forms ``(src, dst)`` and
        ``(src, dst, label)``. Arrows are clipped at the outline of the blocks and junctions
        they join; a branch is a :class:`Point` with ``dot=True`` that two arrows leave.
    ax : matplotlib Axes, optional
        Draw into this axes; a new figure sized to the diagram (at most 6.4 in wide) otherwise.
    title : str, optional
        Axes title.
    fontsize : float
        Font size of signal labels and signs (block labels are one point larger).
    margin : float
        Empty border around the drawing, in diagram units.

    Returns
    -------
    fig : matplotlib Figure
    ax : matplotlib Axes
        Equal aspect, no axis frame or ticks.

    Examples
    --------
    The thesis' Fig. 3.2, a system with output noise:

    >>> from npqft.plot import Arrow, Block, Point, Sum, block_diagram
    >>> nodes = {"u": Point((0, 0)), "G": Block("$G(q)$", (1.3, 0)), "s": Sum((2.6, 0)),
    ...          "v": Point((2.6, 1.0)), "y": Point((3.8, 0))}
    >>> links = [("u", "G", "$u(t_k)$"), Arrow("G", "s", sign="+"),
    ...          Arrow("v", "s", "$v(t_k)$", sign="+", label_side="right"),
    ...          ("s", "y", "$y(t_k)$")]
    >>> fig, ax = block_diagram(nodes, links)
    >>> len(ax.patches)  # the block, the junction and four arrow heads
    6
    """
    arrows = [_as_arrow(link, i) for i, link in enumerate(links)]
    _check(nodes, arrows)
    x0, x1, y0, y1 = _extent(nodes, arrows)
    x0, x1, y0, y1 = x0 - margin, x1 + margin, y0 - margin, y1 + margin
    if ax is None:
        scale = min(_INCH_PER_UNIT, _MAX_WIDTH_IN / (x1 - x0))
        size = ((x1 - x0) * scale, max((y1 - y0) * scale, 0.8))
        fig, ax = new_figure(figsize=size)
    else:
        fig = ax.figure
    for node in nodes.values():
        _draw_node(ax, node, fontsize)
    for a in arrows:
        _draw_arrow(ax, a, nodes, fontsize)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return fig, ax
