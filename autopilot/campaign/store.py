"""The result store of a campaign directory.

- `runs.jsonl`: one JSON line per finished run, appended and fsynced as the run finishes, so
  an interrupt (Ctrl-C, SIGTERM, kill -9 of the driver or a worker) loses no finished run. A
  torn last line (the driver killed mid-write) is ignored on reading. Runs are keyed by the
  case's hash and the code's git revision: running the campaign again skips what is done.
- `runs.parquet`: the same rows as a table (one column per axis and metric), written at the end
  of every `campaign run`, for pandas, polars, DuckDB or Arrow users.
"""

from __future__ import annotations

import json
import math
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIRST_COLUMNS = ("campaign", "spec_hash", "case_hash", "git_rev", "plant", "controller", "scenario", "seed")
STATUS_COLUMNS = ("status", "error", "attempts", "worker", "wall_s")
INT_COLUMNS = ("seed", "attempts")  # the parquet column types; every other column is a float
TEXT_COLUMNS = tuple(c for c in (*FIRST_COLUMNS, *STATUS_COLUMNS) if c not in (*INT_COLUMNS, "wall_s"))


def git_revision(root: str = ROOT) -> str:
    """HEAD's short hash, with `+` and a hash of the uncommitted diff of the code when the work
    tree differs from it (so edited code is never taken for the committed one); 'unknown'
    outside a git checkout."""
    try:
        head = subprocess.run(
            ["git", "-C", root, "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        diff = subprocess.run(
            ["git", "-C", root, "diff", "HEAD", "--", "autopilot", "plants"],
            capture_output=True,
            timeout=20,
            check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if not diff:
        return head
    import hashlib

    return f"{head}+{hashlib.sha256(diff).hexdigest()[:8]}"


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


class ResultStore:
    def __init__(self, out_dir: str) -> None:
        self.dir = out_dir
        os.makedirs(out_dir, exist_ok=True)
        self.jsonl = os.path.join(out_dir, "runs.jsonl")
        self.parquet = os.path.join(out_dir, "runs.parquet")

    def rows(self) -> list[dict]:
        """Every stored row (a later row for the same case and revision replaces the earlier)."""
        if not os.path.exists(self.jsonl):
            return []
        out: dict[tuple, dict] = {}
        with open(self.jsonl, encoding="utf-8") as f:
            for line in f:
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a torn last line
                out[(row["case_hash"], row["git_rev"])] = row
        return list(out.values())

    def done(self, rev: str, include_failed: bool = True) -> set[str]:
        return {r["case_hash"] for r in self.rows() if r["git_rev"] == rev and (include_failed or r["status"] == "ok")}

    def append(self, row: dict) -> None:
        line = json.dumps({k: _clean(v) for k, v in row.items()}, allow_nan=False) + "\n"
        fd = os.open(self.jsonl, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            size = os.fstat(fd).st_size
            if size and os.pread(fd, 1, size - 1) != b"\n":
                line = "\n" + line  # end a torn line first, so this row stays whole
            os.write(fd, line.encode())
            os.fsync(fd)
        finally:
            os.close(fd)

    def write_parquet(self, rows: list[dict]) -> str:
        """runs.parquet from `rows`, atomically (temp file, rename)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        cols = list(FIRST_COLUMNS)
        for r in rows:
            for k in r:
                if k not in cols:
                    cols.append(k)
        order = [c for c in cols if c not in STATUS_COLUMNS] + [c for c in STATUS_COLUMNS if c in cols]
        data = {}
        for c in order:
            vals = [r.get(c) for r in rows]
            if c in TEXT_COLUMNS:
                data[c] = pa.array([None if v is None else str(v) for v in vals], pa.string())
            elif c in INT_COLUMNS:
                data[c] = pa.array(vals, pa.int64())
            else:
                data[c] = pa.array([math.nan if v is None else float(v) for v in vals], pa.float64())
        tmp = self.parquet + ".tmp"
        pq.write_table(pa.table(data), tmp)
        os.replace(tmp, self.parquet)
        return self.parquet


def read_rows(path: str) -> list[dict]:
    """Rows of a campaign directory (runs.parquet, else runs.jsonl) or of a .parquet file."""
    pq_path = path if path.endswith(".parquet") else os.path.join(path, "runs.parquet")
    if os.path.exists(pq_path):
        import pyarrow.parquet as pq

        return pq.read_table(pq_path).to_pylist()
    rows = ResultStore(path).rows() if os.path.isdir(path) else []
    if not rows:
        raise FileNotFoundError(f"{path}: no runs.parquet or runs.jsonl (not a campaign directory?)")
    return rows
