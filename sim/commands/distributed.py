"""``ucql learn-distributed SCENARIO --workers N``: several simulated lobbies learn one Q-function
on Ray (actors send transitions or Q deltas, a learner merges and broadcasts); ``--compare
1,2,4`` runs each worker count on the same test passersby and prints episodes and wall time to
the target After accuracy, and whether the joint policy is as good as one lobby's."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path
from typing import Any


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file or name (e.g. paper_lobby)")
    p.add_argument("--workers", type=int, default=2, help="lobbies learning at once (default 2)")
    p.add_argument(
        "--compare",
        default=None,
        help="comma-separated worker counts to run one after another, e.g. 1,2,4",
    )
    p.add_argument(
        "--backend",
        choices=("ray", "inline"),
        default="ray",
        help="ray: Ray actors (default); inline: the same lobbies in this process",
    )
    p.add_argument("--address", default=None, help="join this Ray cluster")
    p.add_argument("--merge", choices=("transitions", "deltas"), default="transitions")
    p.add_argument(
        "--sync-minutes",
        type=float,
        default=10.0,
        help="simulated minutes per lobby between broadcasts (default 10)",
    )
    p.add_argument(
        "--learn-hours",
        type=float,
        default=13.5,
        help="lobby hours of learning, all lobbies together (default 13.5 = 3 days)",
    )
    p.add_argument(
        "--eval-every",
        type=float,
        default=1.5,
        help="learning hours (all lobbies) between evaluations (default 1.5)",
    )
    p.add_argument("--eval-hours", type=float, default=13.5, help="test hours per evaluation")
    p.add_argument(
        "--final-eval-hours",
        type=float,
        default=26.7,
        help="test hours of the final policy (default 26.7, the paper's After)",
    )
    p.add_argument("--target-accuracy", type=float, default=0.75)
    p.add_argument("--stop-at-target", action="store_true")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=None, help="default: runs/distributed/<scenario>")
    p.add_argument("--quiet", action="store_true")


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from sim.distributed import DistributedConfig
    from sim.distributed_report import compare_rows, format_compare, plot_curves
    from sim.scenario import load_scenario, scenario_path
    from ucql.errors import ConfigError, UcqlError
    from ucql.fileio import write_json_atomic

    scenario = load_scenario(scenario_path(args.scenario))
    counts = [args.workers]
    if args.compare:
        try:
            counts = [int(c) for c in args.compare.split(",") if c.strip()]
        except ValueError:
            raise UcqlError(f"--compare: not a list of worker counts: {args.compare!r}") from None
    try:
        base = DistributedConfig(
            workers=counts[0],
            sync_minutes=args.sync_minutes,
            merge=args.merge,
            learn_hours=args.learn_hours,
            eval_every_hours=args.eval_every,
            eval_hours=args.eval_hours,
            final_eval_hours=args.final_eval_hours,
            target_accuracy=args.target_accuracy,
            stop_at_target=args.stop_at_target,
            seed=args.seed,
        )
        configs = [replace(base, workers=n) for n in counts]
    except ValueError as exc:
        raise ConfigError(str(exc), key="command line") from None
    out = args.out or Path("runs") / "distributed" / scenario.name
    results: list = []
    session: contextlib.AbstractContextManager = contextlib.nullcontext()
    if args.backend == "ray":  # one Ray instance for every worker count (it starts in seconds)
        from sim.parallel import ray_session

        session = ray_session(max(counts), args.address)
    with session:
        _run_all(args, scenario, configs, out, results)
    rows = compare_rows(results)
    write_json_atomic(out / "compare.json", {"rows": rows})
    plot_curves(results, out / "learning_curves.png")
    print(format_compare(rows))
    print(
        f"\nwrote {out}/: compare.json, learning_curves.png, workers<N>/distributed.json, "
        "workers<N>/q_final.npz"
    )
    return 0


def _run_all(
    args: argparse.Namespace, scenario: Any, configs: list, out: Path, results: list
) -> None:
    """Each worker count in turn; its table and evaluations into out/workers<N>/."""
    from sim.distributed import learn_distributed
    from ucql.fileio import write_json_atomic
    from ucql.policy_io import save_policy

    for cfg in configs:
        say = (
            (lambda _l: None)
            if args.quiet
            else (lambda line, n=cfg.workers: print(f"[{n} worker(s)] {line}", file=sys.stderr))
        )
        r = learn_distributed(
            scenario, cfg, backend=args.backend, address=args.address, progress=say
        )
        results.append(r)
        run_dir = out / f"workers{cfg.workers}"
        write_json_atomic(run_dir / "distributed.json", r.to_dict())
        save_policy(
            run_dir / "q_final.npz",
            r.table.q,
            r.table.temperatures,
            r.table.update_counts,
            {
                "name": f"Q_A, distributed UCQL ({cfg.workers} lobbies)",
                "scenario": scenario.name,
                "seed": cfg.seed,
                "config": r.to_dict()["config"],
            },
        )
