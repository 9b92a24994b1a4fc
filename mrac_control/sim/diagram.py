"""Block diagram of an interconnected system, from the live system.

`connection_table` reads the connection matrices of a
`control.InterconnectedSystem` (``connect_map``, ``input_map``,
``output_map``) and the signal labels of its blocks; `draw_block_diagram`
lays the blocks out in columns along the signal flow and draws the named
signals between them. For the TWR tracking loop this is the paper's
Figure 2 (the MRAC block diagram), drawn from code.
"""

import re
from typing import NamedTuple, Optional

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyBboxPatch

__all__ = ["Connection", "connection_table", "draw_block_diagram"]


class Connection(NamedTuple):
    """One signal path of an interconnected system.

    A named tuple, built by `connection_table`; the parameters are its
    fields.

    Parameters
    ----------
    source : str or None
        Name of the block that produces the signal; None for an external
        input of the system.
    source_signal : str
        Output label of `source` (or the system's input label).
    dest : str or None
        Name of the block that reads the signal; None for an external
        output of the system.
    dest_signal : str
        Input label of `dest` (or the system's output label).
    gain : float
        Entry of the connection matrix (1 for connection by name).
    """

    source: Optional[str]
    source_signal: str
    dest: Optional[str]
    dest_signal: str
    gain: float = 1.0

    @property
    def kind(self):
        """``'input'``, ``'output'`` or ``'internal'``."""
        if self.source is None:
            return "input"
        return "output" if self.dest is None else "internal"

    def __str__(self):
        src = (self.source_signal if self.source is None
               else f"{self.source}.{self.source_signal}")
        dst = (self.dest_signal if self.dest is None
               else f"{self.dest}.{self.dest_signal}")
        gain = "" if self.gain == 1 else f"  (gain {self.gain:g})"
        return f"{src} -> {dst}{gain}"


def _check_system(sys):
    if not isinstance(sys, ct.InterconnectedSystem):
        raise TypeError(f"sys: expected a control.InterconnectedSystem "
                        f"(from control.interconnect), got "
                        f"{type(sys).__name__}")
    return sys


def _locate(offsets, sizes, index):
    """Map a global signal index to (block, local index)."""
    block = int(np.searchsorted(offsets, index, side="right") - 1)
    while sizes[block] == 0 or index - offsets[block] >= sizes[block]:
        block += 1
    return block, index - offsets[block]


def connection_table(sys):
    """List the signal connections of an interconnected system.

    Read from the system's connection matrices, so it is the wiring
    `control.interconnect` actually made (connections by name or
    explicit ones), including external inputs and outputs.

    Parameters
    ----------
    sys : control.InterconnectedSystem
        E.g. ``mrac_control.twr.build_loop(paper_scenario())[0]``.

    Returns
    -------
    list of Connection
        External inputs first, then block-to-block connections, then
        external outputs, each in the order of the system's signals.
        ``str(c)`` reads ``'posture_error.x_e -> mrac.x_e'``;
        ``pandas.DataFrame(table)`` gives a table.

    Raises
    ------
    TypeError
        If `sys` is not a `control.InterconnectedSystem`.

    Notes
    -----
    An external output taken from a block's *input* (python-control
    allows it) is listed with that block and input label as its source.
    """
    sys = _check_system(sys)
    blocks = sys.syslist
    in_sizes = [b.ninputs for b in blocks]
    out_sizes = [b.noutputs for b in blocks]
    in_off = np.cumsum([0] + in_sizes[:-1])
    out_off = np.cumsum([0] + out_sizes[:-1])
    n_out = sum(out_sizes)

    def block_input(row):
        b, k = _locate(in_off, in_sizes, row)
        return blocks[b].name, blocks[b].input_labels[k]

    def block_output(col):
        if col >= n_out:
            return block_input(col - n_out)
        b, k = _locate(out_off, out_sizes, col)
        return blocks[b].name, blocks[b].output_labels[k]

    table = []
    input_map = np.asarray(sys.input_map)
    for col, label in enumerate(sys.input_labels):
        for row in np.flatnonzero(input_map[:, col]):
            table.append(Connection(None, label, *block_input(row),
                                    float(input_map[row, col])))
    connect_map = np.asarray(sys.connect_map)
    for row, col in zip(*np.nonzero(connect_map)):
        table.append(Connection(*block_output(col), *block_input(row),
                                float(connect_map[row, col])))
    output_map = np.asarray(sys.output_map)
    for row, label in enumerate(sys.output_labels):
        for col in np.flatnonzero(output_map[row]):
            table.append(Connection(*block_output(col), None, label,
                                    float(output_map[row, col])))
    return table


_INDEXED = re.compile(r"^(?P<base>.*)\[(?P<index>\d+)\]$")


def _compact(names):
    """Join signal names, writing runs x[0], x[1], x[2] as x[0..2]."""
    parts, run = [], []

    def flush():
        if len(run) >= 3:
            base = _INDEXED.match(run[0])["base"]
            first = _INDEXED.match(run[0])["index"]
            last = _INDEXED.match(run[-1])["index"]
            parts.append(f"{base}[{first}..{last}]")
        else:
            parts.extend(run)
        run.clear()

    for name in names:
        match = _INDEXED.match(name)
        if run and match:
            prev = _INDEXED.match(run[-1])
            if (match["base"] == prev["base"]
                    and int(match["index"]) == int(prev["index"]) + 1):
                run.append(name)
                continue
        flush()
        if match:
            run.append(name)
        else:
            parts.append(name)
    flush()
    return ", ".join(parts)


def _signal_label(conns):
    """Label of a bundle of connections between the same two ends."""
    names = []
    for c in conns:
        name = c.source_signal if c.source_signal == c.dest_signal \
            else f"{c.source_signal}\u2192{c.dest_signal}"
        if c.gain != 1:
            name = f"{c.gain:g}\u00b7{name}"
        if name not in names:
            names.append(name)
    return _compact(names)


def _layers(names, edges, fed):
    """Column of each block: longest path along the forward edges.

    Back edges (those closing a loop) are found by a depth-first search
    started at the blocks fed by external inputs, in system order.
    """
    succ = {v: sorted({d for s, d in edges if s == v},
                      key=names.index) for v in names}
    state, back, order = {}, set(), []

    def visit(v):
        state[v] = "open"
        for w in succ[v]:
            if state.get(w) == "open":
                back.add((v, w))
            elif w not in state:
                visit(w)
        state[v] = "done"
        order.append(v)

    for v in [*fed, *names]:
        if v not in state:
            visit(v)
    forward = [(s, d) for s, d in edges if (s, d) not in back]
    layer = {v: 0 for v in names}
    for v in reversed(order):  # topological order of the forward graph
        for s, d in forward:
            if s == v:
                layer[d] = max(layer[d], layer[v] + 1)
    # Blocks nobody feeds sit just before their first successor.
    for v in names:
        preds = [s for s, d in forward if d == v]
        succs = [layer[d] for s, d in forward if s == v]
        if not preds and succs:
            layer[v] = min(succs) - 1
    low = min(layer.values())
    return {v: layer[v] - low for v in names}, back


def _rows(names, layer, edges):
    """Row of each block in its column, by the rows of its feeders."""
    row = {}
    for col in range(max(layer.values()) + 1):
        members = [v for v in names if layer[v] == col]

        def key(v):
            feeders = [row[s] for s, d in edges if d == v and s in row]
            return (np.mean(feeders) if feeders else np.inf,
                    names.index(v))

        for i, v in enumerate(sorted(members, key=key)):
            row[v] = i
    return row


def draw_block_diagram(sys, ax=None, *, show_outputs=True, title=None):
    """Draw the blocks of an interconnected system and its signals.

    Blocks (``sys.syslist``) are laid out in columns along the signal
    flow (longest path from the external inputs; the edges that close a
    loop are routed below the diagram), each box showing the block name
    and its number of states. Arrows carry the names of the signals
    they connect, bundled per pair of blocks (``xm[0], xm[1], xm[2]``
    reads ``xm[0..2]``). External inputs enter from the left (or from
    above, for blocks further in); external outputs leave each block as
    a short labelled arrow on top. All from `connection_table`.

    Parameters
    ----------
    sys : control.InterconnectedSystem
        E.g. ``mrac_control.twr.build_loop(paper_scenario())[0]`` (the
        paper's Figure 2) or any loop from `control.interconnect`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into (its axis is turned off); a new figure sized
        to the diagram when omitted.
    show_outputs : bool, optional
        Draw the external outputs (default True).
    title : str, optional
        Axes title; default the system's name.

    Returns
    -------
    matplotlib.figure.Figure
        Each block box is a `matplotlib.patches.FancyBboxPatch` with gid
        ``'block:<name>'``.

    Raises
    ------
    TypeError
        If `sys` is not a `control.InterconnectedSystem`.
    """
    sys = _check_system(sys)
    if not isinstance(show_outputs, bool):
        raise TypeError(f"show_outputs: expected a bool, got "
                        f"{type(show_outputs).__name__}")
    table = connection_table(sys)
    names = [b.name for b in sys.syslist]
    if len(set(names)) != len(names):
        raise ValueError(f"sys: block names must be unique to draw the "
                         f"diagram, got {names}")
    nstates = {b.name: b.nstates for b in sys.syslist}

    bundles = {}
    for c in table:
        if c.kind == "internal":
            bundles.setdefault((c.source, c.dest), []).append(c)
    inputs = {}
    for c in table:
        if c.kind == "input":
            inputs.setdefault(c.source_signal, []).append(c)
    groups = {}  # external input signals with the same destinations
    for label, conns in inputs.items():
        dests = tuple(dict.fromkeys(c.dest for c in conns))
        groups.setdefault(dests, []).append(label)
    outputs = {}
    for c in table:
        if c.kind == "output":
            outputs.setdefault(c.source, []).append(c)

    fed = [d for dests in groups for d in dests]
    layer, back = _layers(names, list(bundles), fed)
    forward = [e for e in bundles if e not in back]
    row = _rows(names, layer, forward)

    # Box width from the longest block name (about 0.11 data units per
    # character at the default figure scale), and the gap for labels.
    w = max(1.7, 0.11 * max(len(v) for v in names) + 0.35)
    dx, dy, h = w + 1.7, 1.7, 0.8
    pos = {v: (layer[v] * dx, row[v] * dy) for v in names}
    occupied = {(layer[v], row[v]) for v in names}
    x_in = -0.85 * dx
    ymax = max(y for _, y in pos.values()) + h / 2
    ymin = -h / 2

    # Plan the routes. Each is [kind, source, dest, label]; kinds:
    # 'straight' (same row, next column), 'elbow' (next column, other
    # row: across, then into the top or bottom of the block), 'top'
    # (over the diagram), 'bottom' (under it: edges closing a loop) and
    # 'in-left' / 'in-top' from an external input.
    routes = []
    for (s, d), conns in bundles.items():
        label = _signal_label(conns)
        if (s, d) in back or layer[d] <= layer[s]:
            kind = "bottom"
        elif layer[d] == layer[s] + 1 and row[d] == row[s]:
            kind = "straight"
        elif layer[d] == layer[s] + 1 and (layer[d], row[s]) not in occupied:
            kind = "elbow"
        else:
            kind = "top"
        routes.append([kind, s, d, label])
    in_nodes = []
    for dests, labels in groups.items():
        node = ("input", _compact(labels))
        in_nodes.append((node, dests))
        for d in dests:
            # Label an input arrow only when the block renames the signal.
            conns = [c for label in labels for c in inputs[label]
                     if c.dest == d]
            renamed = any(c.source_signal != c.dest_signal or c.gain != 1
                          for c in conns)
            routes.append(["in-left" if layer[d] == 0 else "in-top", node,
                           d, _signal_label(conns) if renamed else ""])
    for i, r in enumerate(routes):
        r.append(i)

    # Input nodes: level with their first block in column 0 (their
    # risers to the top lanes side by side), else to the right of those
    # risers, on their highest lane.
    node_x, risers = {}, 0
    for node, dests in in_nodes:
        if any(layer[d] == 0 for d in dests):
            node_x[node] = x_in + 0.2 * risers
            risers += 1
    for node, dests in in_nodes:
        node_x.setdefault(node, x_in + 0.2 * max(risers - 1, 0) + 1.0)

    def x_of(end):
        return node_x[end] if isinstance(end, tuple) else pos[end][0]

    lanes = {}
    for side, kinds in (("top", ("top", "in-top")), ("bottom", ("bottom",))):
        laned = sorted((r for r in routes if r[0] in kinds),
                       key=lambda r: abs(x_of(r[2]) - x_of(r[1])))
        for k, r in enumerate(laned):
            lanes[r[4]] = (ymax + 0.6 + 0.42 * k if side == "top"
                           else ymin - 0.6 - 0.42 * k)
    y_top = max([ymax + 0.6, *lanes.values()])
    y_bot = min([ymin - 0.6, *lanes.values()])
    node_y = {}
    for node, dests in in_nodes:
        level = [pos[d][1] for d in dests if layer[d] == 0]
        node_y[node] = level[0] if level else max(
            lanes[r[4]] for r in routes if r[1] == node)

    # Ports: the arrows that share a side of a box are spread along it,
    # ordered so that they do not cross.
    ports = {}

    def want(block, side, key, order):
        ports.setdefault((block, side), []).append((order, key))

    for kind, s, d, _, i in routes:
        if kind == "straight":
            want(s, "right", (i, 0), -pos[d][1])
            want(d, "left", (i, 1), 0)
        elif kind == "elbow":
            want(s, "right", (i, 0), -pos[d][1])
            want(d, "top" if pos[s][1] > pos[d][1] else "bottom", (i, 1),
                 abs(pos[s][1] - pos[d][1]))
        elif kind == "in-left":
            want(d, "left", (i, 1), -node_y[s])
        elif kind == "top":
            want(s, "top", (i, 0), -lanes[i] - 100)
            want(d, "top", (i, 1), lanes[i])
        elif kind == "in-top":
            want(d, "top", (i, 1), lanes[i])
        else:
            want(s, "bottom", (i, 0), lanes[i])
            want(d, "bottom", (i, 1), -lanes[i] - 100)
    if show_outputs:
        for v in outputs:
            want(v, "top", ("out", v), np.inf)

    def port(block, side, key):
        keys = [k for _, k in sorted(ports[(block, side)],
                                     key=lambda item: item[0])]
        frac = (keys.index(key) + 1) / (len(keys) + 1)
        x, y = pos[block]
        if side in ("left", "right"):
            return (x + (w / 2 if side == "right" else -w / 2),
                    y + h / 2 - frac * h)
        return (x - w / 2 + frac * w,
                y + (h / 2 if side == "top" else -h / 2))

    ncols = max(layer.values()) + 1
    xlim = (x_in - 1.0, (ncols - 1) * dx + w / 2 + 2.2)
    ylim = (y_bot - 0.5, y_top + 0.5)
    if ax is None:
        scale = min(1.0, 18 / (xlim[1] - xlim[0]))
        fig, ax = plt.subplots(figsize=(scale * (xlim[1] - xlim[0]),
                                        scale * (ylim[1] - ylim[0]) + 0.4))
        fig.subplots_adjust(left=0, right=1, bottom=0,
                            top=1 - 0.4 / fig.get_figheight())
    else:
        fig = ax.figure
    # Font size from the drawing's scale (points per data unit), so a
    # diagram drawn into small axes keeps its labels inside the boxes.
    box = ax.get_position()
    ppu = 72 * min(box.width * fig.get_figwidth() / (xlim[1] - xlim[0]),
                   box.height * fig.get_figheight() / (ylim[1] - ylim[0]))
    font = float(np.clip(8.5 * ppu / 57.6, 3.0, 10.0))
    arrow = dict(arrowstyle="-|>", color="0.2", lw=1.1,
                 shrinkA=0, shrinkB=0, mutation_scale=1.3 * font)
    tag = dict(fontsize=font, ha="center", va="center", color="0.1",
               zorder=4, bbox=dict(boxstyle="round,pad=0.15", fc="white",
                                   ec="none", alpha=0.9))

    def polyline(points, label=None, label_at=None):
        xs, ys = zip(*points)
        ax.plot(xs[:-1], ys[:-1], color="0.2", lw=1.1, zorder=1)
        ax.annotate("", xy=points[-1], xytext=points[-2], arrowprops=arrow,
                    zorder=2)
        if label:
            ax.text(*label_at, label, **tag)

    for v in names:
        x, y = pos[v]
        box = FancyBboxPatch((x - w / 2, y - h / 2), w, h,
                             boxstyle="round,pad=0.02,rounding_size=0.08",
                             fc="#e8f0fb", ec="#1f4e8c", lw=1.4, zorder=3)
        box.set_gid(f"block:{v}")
        ax.add_patch(box)
        ax.text(x, y + 0.1, v, ha="center", va="center", fontsize=font + 1,
                weight="bold", zorder=4)
        info = (f"{nstates[v]} state{'s' if nstates[v] != 1 else ''}"
                if nstates[v] else "static")
        ax.text(x, y - 0.2, info, ha="center", va="center",
                fontsize=font - 1, color="0.35", zorder=4)

    for node, _ in in_nodes:
        ax.text(node_x[node], node_y[node], node[1], ha="center",
                va="center", fontsize=font, zorder=5, style="italic",
                gid=f"input:{node[1]}",
                bbox=dict(boxstyle="round,pad=0.3", fc="#fdf3e1",
                          ec="#b07000", lw=1.1))

    for kind, s, d, label, i in routes:
        mid = None
        if kind == "straight":
            a, b = port(s, "right", (i, 0)), port(d, "left", (i, 1))
            points = [a, b]
            mid = ((a[0] + b[0]) / 2, a[1] + 0.17)
        elif kind == "elbow":
            a = port(s, "right", (i, 0))
            side = "top" if pos[s][1] > pos[d][1] else "bottom"
            b = port(d, side, (i, 1))
            points = [a, (b[0], a[1]), b]
            mid = ((a[0] + b[0]) / 2, a[1] + 0.17)
        elif kind == "in-left":
            # Starts under the input's label box, which hides the stub.
            a, b = (node_x[s], node_y[s]), port(d, "left", (i, 1))
            xr = pos[d][0] - w / 2 - 0.4
            points = ([a, b] if abs(a[1] - b[1]) < 1e-9
                      else [a, (xr, a[1]), (xr, b[1]), b])
            mid = (xr - 0.1, b[1] + 0.17)
        else:
            lane = lanes[i]
            if kind == "in-top":
                a = (node_x[s], node_y[s])
            else:
                a = port(s, "top" if kind == "top" else "bottom", (i, 0))
            b = port(d, "bottom" if kind == "bottom" else "top", (i, 1))
            points = [a, (a[0], lane), (b[0], lane), b]
            mid = ((a[0] + b[0]) / 2, lane + (0.15 if lane > 0 else -0.15))
        polyline(points, label, mid)

    if show_outputs:
        for v, conns in outputs.items():
            a = port(v, "top", ("out", v))
            b = (a[0] + 0.25, a[1] + 0.32)
            ax.annotate("", xy=b, xytext=a,
                        arrowprops=dict(arrow, color="#2a7a2a", lw=1.0))
            ax.text(b[0] + 0.05, b[1] + 0.02, _signal_label(conns),
                    fontsize=font - 1, color="#2a7a2a", ha="left",
                    va="bottom", style="italic", gid=f"output:{v}")

    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(sys.name if title is None else title)
    return fig
