"""``ucql policy show FILE [--png OUT]`` and ``ucql policy init OUT``."""

from __future__ import annotations

import argparse

import numpy as np

from ucql.actions import Action
from ucql.agent import AgentConfig, initial_q_function
from ucql.config import to_mapping
from ucql.policy_io import load_policy, save_policy
from ucql.states import N_STATES, state_label


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(
        dest="policy_command", metavar="ACTION", required=True, parser_class=type(p)
    )
    show = sub.add_parser("show", help="print a policy's Q table (and render it as a heat map)")
    show.add_argument("file")
    show.add_argument("--png", metavar="OUT", help="write a labelled heat map here")
    init = sub.add_parser("init", help="write the paper's initial Q function Q_B")
    init.add_argument("out")
    init.add_argument("--q-c", type=float, default=1.0, help="Algorithm 5's q_C (default 1)")
    init.add_argument("--q-h", type=float, default=5.0, help="Algorithm 5's q_H (default 5)")


def run(args: argparse.Namespace) -> int:
    if args.policy_command == "init":
        config = AgentConfig(q_c=args.q_c, q_h=args.q_h)
        save_policy(
            args.out,
            initial_q_function(args.q_c, args.q_h),
            metadata={"name": "Q_B", "agent": to_mapping(config)},
        )
        print(f"wrote Q_B to {args.out}")
        return 0
    policy = load_policy(args.file)
    print(format_q_table(policy.q))
    meta = {k: v for k, v in policy.metadata.items() if k not in ("format",)}
    print(f"metadata: {meta}")
    if args.png:
        from ucql.plots import plot_q_heatmap

        plot_q_heatmap(policy.q, args.png, title=f"Q ({policy.metadata.get('name', args.file)})")
        print(f"wrote {args.png}")
    return 0


def format_q_table(q: np.ndarray) -> str:
    header = "state".ljust(30) + "".join(a.symbol.rjust(8) for a in Action) + "  best"
    lines = [header]
    for s in range(N_STATES):
        row = q[s]
        best = (
            Action(int(np.argmax(row))).symbol if np.count_nonzero(row == row.max()) == 1 else "-"
        )
        lines.append(
            state_label(s, long=True).ljust(30) + "".join(f"{v:8.3f}" for v in row) + f"  {best}"
        )
    return "\n".join(lines)
