"""`python -m autopilot campaign run SPEC.toml [--out DIR] [--workers N | --scheduler URL]`,
`campaign show DIR`, `campaign compare DIR_A DIR_B`."""

from __future__ import annotations

import os
import sys


def add_parser(sub) -> None:
    c = sub.add_parser("campaign", help="many flights over a spec's axes, on Dask: run, show, compare")
    cs = c.add_subparsers(dest="campaign_cmd", required=True)
    r = cs.add_parser("run", help="run (or resume) a campaign spec")
    r.add_argument("spec", help="campaign spec (TOML), e.g. missions/campaigns/quad_steps.toml")
    r.add_argument("--out", metavar="DIR", help="results directory (default campaigns/NAME)")
    g = r.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (default: one per core)")
    g.add_argument("--scheduler", metavar="URL", help="an existing Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--retry-failed", action="store_true", help="run the stored failed runs again")
    r.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    s = cs.add_parser("show", help="reprint a campaign's summary table")
    s.add_argument("dir")
    s.add_argument("--metric", action="append", help="only these metrics (repeatable)")
    k = cs.add_parser("compare", help="which cells moved beyond their spread from DIR_A to DIR_B (exit 1 if any)")
    k.add_argument("dir_a")
    k.add_argument("dir_b")
    k.add_argument("--all", action="store_true", help="list every cell metric, not only those that moved")


def main(args) -> int:
    from autopilot.campaign import report

    if args.campaign_cmd == "run":
        return _run(args)
    from autopilot.campaign.store import read_rows

    try:
        if args.campaign_cmd == "show":
            rows = read_rows(args.dir)
            axes, summary = report.summarise(rows)
            print(report.table(axes, summary, args.metric))
            text = report.failures_text(rows)
            if text:
                print(text)
            return 0
        a, b = read_rows(args.dir_a), read_rows(args.dir_b)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    axes, cmp = report.compare(a, b)
    if not cmp:
        print("error: the two campaigns share no cell", file=sys.stderr)
        return 2
    print(report.compare_text(axes, cmp, only_moved=not args.all))
    return 1 if any(r["moved"] for r in cmp) else 0


def _run(args) -> int:
    from autopilot.campaign import report
    from autopilot.campaign.driver import run_campaign
    from autopilot.campaign.spec import SpecError, load_spec

    if args.workers is not None and args.workers < 1:
        print("error: --workers must be at least 1", file=sys.stderr)
        return 2
    try:
        spec = load_spec(args.spec)
    except SpecError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or os.path.join("campaigns", spec.name)
    n = len(spec.cases())
    where = args.scheduler or f"LocalCluster, {args.workers or os.cpu_count()} worker process(es)"
    print(
        f"campaign {spec.name}: {n} runs ({' x '.join(f'{len(v)} {k}' for k, v in spec.axes.items())}) "
        f"on {where}; results in {out}",
        file=sys.stderr,
        flush=True,
    )
    try:
        res = run_campaign(spec, out, args.workers, args.scheduler, args.retry_failed)
    except OSError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from autopilot.campaign.store import ResultStore

    store = ResultStore(out)
    if res.rows:
        store.write_parquet(res.rows)
        axes, summary = report.summarise(res.rows)
        report.write_summary_csv(os.path.join(out, "summary.csv"), axes, summary)
        print(report.table(axes, summary))
        text = report.failures_text(res.rows)
        if text:
            print(text)
        if not args.no_plots and not res.interrupted:
            report.plot_metrics(res.rows, os.path.join(out, "plots"))
    print(
        f"{res.ran} runs now, {res.skipped} already stored, {len(res.rows)}/{n} stored for revision "
        f"{res.git_rev}, {res.wall_s:.1f} s; {out}/runs.parquet, summary.csv"
        + ("" if args.no_plots or res.interrupted else ", plots/"),
        file=sys.stderr,
    )
    if res.interrupted:
        print("interrupted: every finished run is stored; run the same command again to resume", file=sys.stderr)
        return 130
    return 0
