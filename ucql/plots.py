"""Pictures a reader would rather look at than read: Q heat maps (as the paper's figure)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never needs a display
import matplotlib.pyplot as plt
import numpy as np

from ucql.actions import Action
from ucql.fileio import atomic_open
from ucql.states import N_STATES, state_label

__all__ = ["plot_q_heatmap", "save_figure"]


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 130) -> None:
    """Save atomically (a half-written PNG never appears) and free the figure."""
    suffix = Path(path).suffix.lstrip(".") or "png"
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format=suffix, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def plot_q_heatmap(
    q: np.ndarray,
    path: str | Path,
    title: str = "Q function",
    rows: list[int] | None = None,
    annotate: bool = True,
) -> None:
    """Rows = double-Markov states (s_ij: previous i -> current j), columns = actions a0..a9.

    ``rows`` selects a subset of states (the paper shows "the part of the Q function").
    """
    rows = list(range(N_STATES)) if rows is None else list(rows)
    data = np.asarray(q)[rows]
    height = max(3.0, 0.22 * len(rows) + 1.2)
    fig, ax = plt.subplots(figsize=(8.5, height))
    lim = max(float(np.abs(data).max()), 1e-9)
    im = ax.imshow(data, aspect="auto", cmap="RdBu_r", vmin=-lim, vmax=lim, interpolation="nearest")
    ax.set_xticks(
        range(len(Action)),
        [f"{a.symbol} {a.name.lower()}" for a in Action],
        fontsize=6.5,
        rotation=35,
        ha="right",
    )
    ax.set_yticks(range(len(rows)), [state_label(i, long=True) for i in rows], fontsize=6.5)
    ax.set_xlabel("action")
    ax.set_ylabel("state s_ij (previous -> current)")
    ax.set_title(title)
    if annotate:
        for r in range(data.shape[0]):
            for c in range(data.shape[1]):
                if data[r, c] != 0.0:
                    ax.text(
                        c,
                        r,
                        f"{data[r, c]:.2g}",
                        ha="center",
                        va="center",
                        fontsize=5,
                        color="white" if abs(data[r, c]) > 0.6 * lim else "black",
                    )
        for r in range(data.shape[0]):
            best = int(np.argmax(data[r]))
            if np.count_nonzero(data[r] == data[r, best]) > 1:
                continue  # a tie: no single greedy action to mark
            ax.add_patch(
                plt.Rectangle((best - 0.5, r - 0.5), 1, 1, fill=False, lw=0.8, edgecolor="black")
            )
    fig.colorbar(im, ax=ax, fraction=0.03, pad=0.02, label="Q(s, a)")
    save_figure(fig, path)
