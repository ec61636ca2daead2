"""Offline analysis helpers (step-response metrics, scenario runners)."""
