"""``hexapod scenario NAME|all --seeds LIST``: many seeds in parallel, summarised."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from hexapod.scenarios.seeds import (
    format_markdown,
    format_text,
    parse_seeds,
    read_jsonl,
    run_seeds,
    summarise,
)


def run_seed_table(args: argparse.Namespace, names: dict[str, str]) -> int:
    """Run the seeds of one scenario (or all), print the summary (text, JSON or Markdown);
    exit 0 only when every scenario passed on every seed."""
    chosen = list(names) if args.name == "all" else args.name.split(",")
    unknown = [n for n in chosen if n not in names]
    if unknown:
        print(f"unknown scenario(s) {unknown}; known: {', '.join(names)}", file=sys.stderr)
        return 2
    if getattr(args, "resume", False) and not args.jsonl:
        print("--resume needs --jsonl FILE (the runs to keep)", file=sys.stderr)
        return 2
    try:
        seeds = parse_seeds(args.seeds if args.seeds is not None else str(args.seed))
    except ValueError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print(f"--workers must be ≥ 1, not {args.workers}", file=sys.stderr)
        return 2

    done = read_jsonl(args.jsonl) if getattr(args, "resume", False) else []
    log_file = open(args.jsonl, "a", encoding="utf-8") if args.jsonl else None  # noqa: SIM115

    def progress(out: dict[str, Any]) -> None:
        if log_file is not None:
            log_file.write(json.dumps(out) + "\n")
            log_file.flush()
        verdict = "passed" if out["passed"] else "FAILED"
        lines = [f"{out['scenario']} seed {out['seed']}: {verdict} ({out['wall_s']} s)"]
        lines += [f"  {c['name']}: {c['detail']}" for c in out["criteria"] if not c["passed"]]
        lines += [f"  control {k['name']!r} passed" for k in out["controls"] if k["passed"]]
        print("\n".join(lines), file=sys.stderr, flush=True)

    try:
        grouped = run_seeds(
            chosen,
            seeds,
            workers=args.workers,
            ideal_sensors=getattr(args, "ideal_sensors", False),
            on_result=progress,
            done=done,
        )
    finally:
        if log_file is not None:
            log_file.close()
    summaries = [summarise(name, runs) for name, runs in grouped.items()]
    if args.json:
        print(json.dumps({"summaries": [s.to_json() for s in summaries], "runs": grouped}))
    elif args.markdown:
        print(format_markdown(summaries))
    else:
        print("\n\n".join(format_text(s) for s in summaries))
    return 0 if all(s.passed == len(s.seeds) for s in summaries) else 1
