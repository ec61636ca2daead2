"""A controller that is designed on first use instead of at start-up.

A design from the plant's own linearisation (python-control, scipy) costs seconds of import
and solving that a vehicle serving MAVLink should not spend before its first HEARTBEAT.
`Deferred(build)` stands for `build()`: attribute access builds it once (under a lock, so a
warm-up thread may build it too) and then forwards. `reset()` before the build does nothing,
because a fresh design is in its reset state. The result does not depend on when the build
happens: it reads the parameters current at that moment, and any later change redesigns
from the parameters as they then are, as an eager design would have."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any


class Deferred:
    def __init__(self, build: Callable[[], Any]) -> None:
        self._build = build
        self._obj: Any = None
        self._lock = threading.Lock()

    @property
    def built(self) -> bool:
        return self._obj is not None

    def get(self) -> Any:
        """The object, built now if it was not yet (build errors propagate; a later call
        tries again)."""
        obj = self._obj
        if obj is None:
            with self._lock:
                obj = self._obj
                if obj is None:
                    obj = self._obj = self._build()
        return obj

    def reset(self) -> None:
        if self._obj is not None:
            self._obj.reset()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("_build", "_obj", "_lock"):
            raise AttributeError(name)
        return getattr(self.get(), name)
