"""How reports write things down: Markdown tables and numbers, and the figure helpers
(matplotlib is imported only when a figure is drawn)."""

from __future__ import annotations

import math
from pathlib import Path

from .data import has_values

DPI = 100
FIGSIZE = (6.0, 4.0)
FLIP_NOTE = "|turn angle| (deg); every turn here is negative"


# ---------------------------------------------------------------- Markdown
def fmt(v, spec=".4g", none="—"):
    """A number for a table cell: ``none`` for None, ∞ for infinity."""
    if v is None:
        return none
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return format(v, spec)


def fmt_range(lo, hi) -> str:
    return "—" if lo is None or hi is None else f"{lo:.4f} – {hi:.4f}"


def md_cell(c) -> str:
    """A value as the text of a Markdown table cell (pipes escaped, one line)."""
    return str(c).replace("|", "\\|").replace("\n", " ")


def md_table(head: list[str], rows: list[list]) -> list[str]:
    out = ["| " + " | ".join(map(md_cell, head)) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        out.append("| " + " | ".join(map(md_cell, r)) + " |")
    return out + [""]


def code_list(items) -> str:
    """``a``, ``b``: directories as inline code, comma-separated."""
    return ", ".join(f"`{d}`" for d in items)


def missing_note(what: str, keys: list[str], rows) -> str | None:
    """The "Not available" line when no row has some of ``keys``; None when all are there."""
    absent = [k for k in keys if not has_values(rows, k)]
    if absent:
        return (f"*Not available:* the results have no {', '.join(f'`{k}`' for k in absent)} "
                f"values, which {what} needs.")
    return None


# ---------------------------------------------------------------- figures
def pyplot():
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    pyplot().close(fig)


def flip_sign(values) -> bool:
    """Plot magnitudes when every turn is negative (the sign only says which side fired first)."""
    vals = [v for v in values if v is not None]
    return bool(vals) and all(v <= 0 for v in vals) and any(v < 0 for v in vals)


def plot_vs_ca(series, keys_styles, ylabel, path, c_marks=True, title=None, sign=1.0):
    """Metrics of each series against c_a (log axis), the material wave speeds dotted."""
    plt = pyplot()
    many = len({id(s.sweep) for s in series}) > 1
    fig, ax = plt.subplots(figsize=FIGSIZE)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, s in enumerate(series):
        col = colors[i % len(colors)]
        for key, style, name in keys_styles:
            xy = s.xy(key)
            if not xy:
                continue
            lab = s.label(many) + (f" {name}" if name else "")
            ax.plot([x for x, _ in xy], [sign * y for _, y in xy], style, color=col, label=lab)
        if c_marks and s.c_mat:
            ax.axvline(s.c_mat, color=col, ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("activation wave speed $c_a = r\\pi/\\tau$ (m/s)")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
