"""Reports of a campaign: the summary per cell (every axis but the seed), the printed table,
summary.csv, one PNG per metric, and the comparison of two campaign directories."""

from __future__ import annotations

import csv
import math
import os

import numpy as np

from autopilot.campaign.store import FIRST_COLUMNS, STATUS_COLUMNS

NON_METRIC = set(FIRST_COLUMNS) | set(STATUS_COLUMNS)
STAT_COLUMNS = ("count", "mean", "std", "median", "p5", "p95", "failures")


def cell_axes(rows: list[dict]) -> list[str]:
    """plant, controller, scenario and the parameter columns that vary (or are set) in rows."""
    axes = ["plant", "controller", "scenario"]
    for r in rows:
        for k in r:
            if k.isupper() and k not in axes:
                axes.append(k)
    return axes


def metric_names(rows: list[dict]) -> list[str]:
    out = []
    for r in rows:
        for k in r:
            if k not in NON_METRIC and not k.isupper() and k not in out:
                out.append(k)
    return out


def _fmt_val(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def cell_label(cell: tuple, axes: list[str]) -> str:
    parts = []
    for a, v in zip(axes, cell):
        if a in ("plant", "controller", "scenario"):
            parts.append(os.path.basename(str(v)) if str(v).endswith(".waypoints") else str(v))
        elif v is not None:
            parts.append(f"{a}={_fmt_val(v)}")
    return " ".join(parts)


def summarise(rows: list[dict]) -> tuple[list[str], list[dict]]:
    """Per cell and metric: count (finite values of ok runs), mean, std (n-1), median, p5, p95,
    failures (failed runs of the cell). Cells in first-seen order."""
    axes = cell_axes(rows)
    metrics = metric_names(rows)
    cells: dict[tuple, list[dict]] = {}
    for r in rows:
        cells.setdefault(tuple(r.get(a) for a in axes), []).append(r)
    out = []
    for cell, rs in cells.items():
        failures = sum(1 for r in rs if r.get("status") != "ok")
        ok = [r for r in rs if r.get("status") == "ok"]
        for m in metrics:
            vals = np.array([r[m] for r in ok if r.get(m) is not None and math.isfinite(r[m])], dtype=float)
            if not len(vals) and not any(m in r for r in ok):
                continue
            n = len(vals)
            row = dict(zip(axes, cell))
            row.update(
                metric=m,
                count=n,
                failures=failures,
                mean=float(vals.mean()) if n else math.nan,
                std=float(vals.std(ddof=1)) if n > 1 else (0.0 if n else math.nan),
                median=float(np.median(vals)) if n else math.nan,
                p5=float(np.percentile(vals, 5)) if n else math.nan,
                p95=float(np.percentile(vals, 95)) if n else math.nan,
            )
            out.append(row)
        if not ok:
            row = dict(zip(axes, cell))
            row.update(
                metric="-",
                count=0,
                failures=failures,
                mean=math.nan,
                std=math.nan,
                median=math.nan,
                p5=math.nan,
                p95=math.nan,
            )
            out.append(row)
    return axes, out


def write_summary_csv(path: str, axes: list[str], summary: list[dict]) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow([*axes, "metric", *STAT_COLUMNS])
        for s in summary:
            w.writerow(
                [
                    *("" if s[a] is None else s[a] for a in axes),
                    s["metric"],
                    *(f"{s[c]:.6g}" if isinstance(s[c], float) else s[c] for c in STAT_COLUMNS),
                ]
            )
    os.replace(tmp, path)


def table(axes: list[str], summary: list[dict], metrics: list[str] | None = None) -> str:
    """The summary as text: a block per cell, a line per metric."""
    lines = []
    head = f"  {'metric':22} {'n':>4} {'mean':>10} {'std':>10} {'median':>10} {'p5':>10} {'p95':>10}"
    last = None
    for s in summary:
        if metrics and s["metric"] not in metrics and s["metric"] != "-":
            continue
        cell = tuple(s[a] for a in axes)
        if cell != last:
            lines.append(f"{cell_label(cell, axes)}   failures {s['failures']}")
            lines.append(head)
            last = cell
        if s["metric"] == "-":
            lines.append("  (every run failed)")
            continue
        lines.append(
            f"  {s['metric']:22} {s['count']:>4} "
            + " ".join(f"{s[c]:>10.4g}" for c in ("mean", "std", "median", "p5", "p95"))
        )
    return "\n".join(lines)


def failures_text(rows: list[dict], limit: int = 10) -> str:
    bad = [r for r in rows if r.get("status") != "ok"]
    if not bad:
        return ""
    lines = [f"{len(bad)} failed run(s):"]
    for r in bad[:limit]:
        lines.append(f"  {r['plant']} {r['controller']} {r['scenario']} seed {r['seed']}: {r.get('error')}")
    if len(bad) > limit:
        lines.append(f"  ... and {len(bad) - limit} more (runs.parquet, column error)")
    return "\n".join(lines)


def plot_metrics(rows: list[dict], out_dir: str) -> list[str]:
    """One PNG per metric: a box per cell with the runs drawn over it (a strip)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = cell_axes(rows)
    cells: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("status") == "ok":
            cells.setdefault(tuple(r.get(a) for a in axes), []).append(r)
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for m in metric_names(rows):
        data, labels = [], []
        for cell, rs in cells.items():
            vals = [r[m] for r in rs if r.get(m) is not None and math.isfinite(r[m])]
            if vals:
                data.append(vals)
                labels.append(cell_label(cell, axes))
        if not data:
            continue
        fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(data) + 2.0), 4.2))
        ax.boxplot(data, whis=(5, 95), showfliers=False)
        rng = np.random.default_rng(0)
        for i, vals in enumerate(data, 1):
            ax.plot(i + rng.uniform(-0.12, 0.12, len(vals)), vals, "o", ms=3, alpha=0.6, color="tab:blue")
        ax.set_xticks(range(1, len(labels) + 1), labels, rotation=30, ha="right", fontsize=7)
        ax.set_ylabel(m)
        ax.set_title(f"{m} per cell (box: quartiles, whiskers p5-p95; dots: runs)", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        path = os.path.join(out_dir, f"{m}.png")
        fig.savefig(path, dpi=80)
        plt.close(fig)
        written.append(path)
    return written


def compare(rows_a: list[dict], rows_b: list[dict], factor: float = 2.0) -> tuple[list[str], list[dict]]:
    """Cells and metrics present in both. A cell moved when its mean changed by more than
    `factor` standard errors of the difference (Welch: sqrt(sA^2/nA + sB^2/nB)); for spreads of
    zero (deterministic runs) any change beyond 1e-9 of the value moves it."""
    axes_a, sa = summarise(rows_a)
    axes_b, sb = summarise(rows_b)
    axes = [a for a in axes_a if a in axes_b]
    index_b = {(tuple(s.get(a) for a in axes), s["metric"]): s for s in sb}
    out = []
    for s in sa:
        o = index_b.get((tuple(s.get(a) for a in axes), s["metric"]))
        if o is None or s["metric"] == "-" or not s["count"] or not o["count"]:
            continue
        d = o["mean"] - s["mean"]
        se = math.sqrt(s["std"] ** 2 / s["count"] + o["std"] ** 2 / o["count"])
        tol = factor * se if se > 0 else 1e-9 * max(1.0, abs(s["mean"]))
        out.append(
            {
                **{a: s[a] for a in axes},
                "metric": s["metric"],
                "mean_a": s["mean"],
                "mean_b": o["mean"],
                "delta": d,
                "se": se,
                "moved": abs(d) > tol,
                "failures_a": s["failures"],
                "failures_b": o["failures"],
            }
        )
    return axes, out


def compare_text(axes: list[str], rows: list[dict], only_moved: bool = True) -> str:
    moved = [r for r in rows if r["moved"]]
    lines = [
        f"{len(moved)} of {len(rows)} cell metrics moved beyond their spread (|mean B - mean A| > 2 standard errors)"
    ]
    shown = moved if only_moved else rows
    if shown:
        lines.append(f"  {'cell':44} {'metric':20} {'mean A':>10} {'mean B':>10} {'delta':>10} {'2 se':>9}")
    for r in shown:
        label = cell_label(tuple(r[a] for a in axes), axes)
        lines.append(
            f"  {label[:44]:44} {r['metric'][:20]:20} {r['mean_a']:>10.4g} {r['mean_b']:>10.4g} "
            f"{r['delta']:>+10.3g} {2 * r['se']:>9.3g}" + ("  moved" if r["moved"] else "")
        )
    fa = {tuple(r[a] for a in axes): (r["failures_a"], r["failures_b"]) for r in rows}
    for cell, (x, y) in fa.items():
        if x != y:
            lines.append(f"  {cell_label(cell, axes)}: failures {x} -> {y}")
    return "\n".join(lines)
