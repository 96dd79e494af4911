"""Distributed learning runs side by side: time to the target per worker count, and whether the
policy the lobbies learned together is as good as one lobby's.

"As good" is tested, not eyeballed: each final policy meets the same test passersby as the
one-worker (single-lobby) policy, and a two-sided pooled two-proportion z-test on their After
accuracies says whether the difference is more than test noise. Together with N_u and N_d per
hour, that is what a reader should trust.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sim.distributed import DistributedResult
from ucql.stats import ConfusionMatrix, one_sided_proportion_test

__all__ = ["compare_rows", "format_compare", "plot_curves"]


def _matrix(d: dict[str, Any]) -> ConfusionMatrix:
    return ConfusionMatrix(d["tp"], d["fp"], d["fn"], d["tn"])


def compare_rows(results: list[DistributedResult]) -> list[dict[str, Any]]:
    """One row per run: the target, the final policy and the test against the first run."""
    base = results[0]
    rows = []
    for r in results:
        hit = r.reached
        p_two = float("nan")
        if r is not base:
            p = one_sided_proportion_test(_matrix(base.final), _matrix(r.final)).p_value
            p_two = min(1.0, 2 * min(p, 1 - p))
        rows.append(
            {
                "workers": r.config.workers,
                "target": r.config.target_accuracy,
                "reached": hit is not None,
                "episodes_to_target": hit["episodes"] if hit else None,
                "episodes_to_target_per_worker": hit["episodes_per_worker"] if hit else None,
                "lobby_hours_to_target": hit["learn_hours"] if hit else None,
                # what a real deployment waits: every lobby learns at once
                "hours_per_lobby_to_target": hit["learn_hours"] / r.config.workers if hit else None,
                "wall_s_to_target": hit["train_wall_s"] if hit else None,
                "final_accuracy": r.final["accuracy"],
                "final_episodes": r.final["episodes"],
                "final_nu_per_h": r.final["nu_per_h"],
                "final_nd_per_h": r.final["nd_per_h"],
                "best_eval_accuracy": max(e["accuracy"] for e in r.evaluations),
                "learn_episodes": r.episodes,
                "learn_hours": r.rounds * r.config.workers * r.config.sync_minutes / 60.0,
                "train_wall_s": r.train_wall_s,
                "p_vs_first": p_two,
            }
        )
    return rows


def format_compare(rows: list[dict[str, Any]]) -> str:
    """The table printed by ``ucql learn-distributed --compare``."""

    def f(v: Any, spec: str) -> str:
        return "-" if v is None else format(v, spec)

    base_wall = rows[0]["wall_s_to_target"]
    head = (
        f"{'workers':>7} {'ep→target':>9} {'per wkr':>8} {'lobby-h':>8} {'h/lobby':>8} "
        f"{'wall s':>7} {'speed-up':>8} | {'final acc':>9} {'N_u/h':>6} {'N_d/h':>6} "
        f"{'p vs 1':>7} {'train s':>8}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        speed = (base_wall / r["wall_s_to_target"]) if base_wall and r["wall_s_to_target"] else None
        lines.append(
            f"{r['workers']:>7} {f(r['episodes_to_target'], 'd'):>9} "
            f"{f(r['episodes_to_target_per_worker'], '.1f'):>8} "
            f"{f(r['lobby_hours_to_target'], '.1f'):>8} "
            f"{f(r.get('hours_per_lobby_to_target'), '.2f'):>8} "
            f"{f(r['wall_s_to_target'], '.2f'):>7} "
            f"{f(speed, '.2f'):>8} | {r['final_accuracy']:>9.3f} {r['final_nu_per_h']:>6.2f} "
            f"{r['final_nd_per_h']:>6.2f} {f(_finite(r['p_vs_first']), '.3f'):>7} "
            f"{r['train_wall_s']:>8.2f}"
        )
    target = rows[0]["target"]
    lines.append(
        f"target: After accuracy >= {target:.2f} on the fixed test passersby; '-' = not reached. "
        "lobby-h: learning hours of all lobbies; h/lobby: what a deployment of that many robots "
        "waits. wall s = learning only (rounds, merges, broadcasts), evaluations excluded. "
        "p vs 1: two-sided test of the final accuracy against the one-worker (single-lobby) "
        "policy, on the same test passersby."
    )
    return "\n".join(lines)


def _finite(v: float) -> float | None:
    return None if v != v else v  # NaN -> None (shown as "-")


def plot_curves(results: list[DistributedResult], path: Path) -> None:
    """After accuracy and N_d per hour against learning episodes (all workers), one line per
    worker count, with the target."""
    import matplotlib.pyplot as plt

    from ucql.plots import save_figure

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for r in results:
        xs = [e["episodes"] for e in r.evaluations]
        a1.plot(
            xs,
            [e["accuracy"] for e in r.evaluations],
            "o-",
            ms=3,
            label=f"{r.config.workers} worker(s)",
        )
        a2.plot(
            xs,
            [e["nd_per_h"] for e in r.evaluations],
            "o-",
            ms=3,
            label=f"{r.config.workers} worker(s)",
        )
    a1.axhline(results[0].config.target_accuracy, ls="--", c="k", lw=0.8, label="target")
    a1.set_xlabel("learning episodes (all lobbies)")
    a1.set_ylabel("After accuracy (learning off)")
    a2.set_xlabel("learning episodes (all lobbies)")
    a2.set_ylabel("N_d per hour (After test)")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("distributed UCQL: the same test passersby for every worker count")
    save_figure(fig, path)
