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


def _stars(p_value: float) -> str:
    return "**" if p_value < 0.01 else ("*" if p_value < 0.05 else "n.s.")


def plot_accuracy(conditions: dict[str, dict], p_value: float, path: str | Path) -> None:
    """Left: Before/After accuracy with the significance marked (the paper's figure). Right:
    service users and discomfort events per hour for every policy, the pair a reader should
    trust (accuracy alone rewards never calling)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [1, 2]})
    names = [n for n in ("before", "after") if n in conditions]
    acc = [conditions[n]["accuracy"] for n in names]
    bars = ax1.bar([n.title() for n in names], acc, color=["#9db4d0", "#2f5d8c"][: len(names)])
    for bar, value in zip(bars, acc, strict=True):
        ax1.text(bar.get_x() + bar.get_width() / 2, value + 0.02, f"{value:.3f}", ha="center")
    if len(names) == 2:
        top = max(acc) + 0.12
        ax1.plot([0, 0, 1, 1], [top - 0.03, top, top, top - 0.03], color="black", lw=1)
        ax1.text(0.5, top + 0.01, f"{_stars(p_value)}  p = {p_value:.2g}", ha="center")
    ax1.set_ylim(0, 1.2)
    ax1.set_ylabel("accuracy (TP + TN) / N")
    ax1.set_title("Accuracy, one-sided test")
    labels = list(conditions)
    x = np.arange(len(labels))
    nu = [conditions[n]["n_used"] / max(conditions[n]["hours"], 1e-9) for n in labels]
    nd = [conditions[n]["n_discomfort"] / max(conditions[n]["hours"], 1e-9) for n in labels]
    ax2.bar(x - 0.2, nu, 0.4, label="service users / h (N_u, up)", color="#3a8f5c")
    ax2.bar(x + 0.2, nd, 0.4, label="discomfort events / h (N_d, down)", color="#c0504d")
    ax2.set_xticks(x, [n.replace("_", " ") for n in labels])
    ax2.set_ylabel("per hour")
    ax2.set_title("What the robot achieved")
    ax2.legend(fontsize=8)
    save_figure(fig, path)


def plot_learning_curve(days: list[dict], path: str | Path) -> None:
    """Accuracy, N_u per hour and N_d per hour for each simulated day of learning."""
    fig, ax1 = plt.subplots(figsize=(7, 4))
    d = np.arange(1, len(days) + 1)
    ax1.plot(d, [x["accuracy"] for x in days], "o-", color="#2f5d8c", label="accuracy")
    ax1.set_ylim(0, 1)
    ax1.set_xlabel("learning day")
    ax1.set_ylabel("accuracy")
    ax2 = ax1.twinx()
    ax2.plot(
        d,
        [x["n_used"] / max(x["hours"], 1e-9) for x in days],
        "s--",
        color="#3a8f5c",
        label="N_u / h",
    )
    ax2.plot(
        d,
        [x["n_discomfort"] / max(x["hours"], 1e-9) for x in days],
        "^--",
        color="#c0504d",
        label="N_d / h",
    )
    ax2.set_ylabel("per hour")
    lines = ax1.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax1.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="lower right", fontsize=8)
    ax1.set_title("Learning (UCQL from Q_B)")
    ax1.set_xticks(d)
    save_figure(fig, path)
