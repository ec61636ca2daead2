"""Campaigns: many flights over the product of a spec's axes (plant, controller, scenario, seed,
any parameter), run in process in simulated time, distributed by Dask, stored as they finish.

- `spec`: the TOML spec, its validation (line and reason) and the cases it expands to.
- `scenarios`: what each plant can fly in a campaign, and the controllers it has.
- `runner`: `run_case(case) -> row`, a pure function of the case (no Dask import).
- `store`: the result store (one JSON line per finished run, fsynced), runs.parquet.
- `driver`: the Dask driver (LocalCluster or `--scheduler`), retries and progress.
- `report`: summary.csv, the printed table, PNGs, `show` and `compare`.
- `cli`: `python -m autopilot campaign run|show|compare`.
"""
