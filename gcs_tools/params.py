"""Parameter get/set/dump over PARAM_REQUEST_READ, PARAM_SET and PARAM_REQUEST_LIST."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from formats.numbers import to_float32
from formats.paramfile import format_params, iter_pairs
from gcs_tools.connect import Message, VehicleLink, mavlink
from gcs_tools.errors import ParamError, ParamFileError, ParamNotFoundError, ParamRefusedError, ParamTimeoutError

PARAM_ID_LEN = 16
NO_INDEX = 65535  # param_index of a PARAM_VALUE sent in answer to a by-name read
LIST_REQUESTS = 8  # PARAM_REQUEST_LIST tries before giving up (one PARAM_VALUE is enough)
INTEGER_TYPES = frozenset(
    {
        mavlink.MAV_PARAM_TYPE_UINT8,
        mavlink.MAV_PARAM_TYPE_INT8,
        mavlink.MAV_PARAM_TYPE_UINT16,
        mavlink.MAV_PARAM_TYPE_INT16,
        mavlink.MAV_PARAM_TYPE_UINT32,
        mavlink.MAV_PARAM_TYPE_INT32,
    }
)


@dataclass(frozen=True)
class ParamValue:
    """One PARAM_VALUE as received."""

    name: str
    value: float
    type: int
    index: int
    count: int


def normalize_name(name: str) -> str:
    """Upper-case parameter name; ValueError if empty or longer than 16 characters."""
    clean = name.strip().upper()
    if not clean or len(clean) > PARAM_ID_LEN or not clean.isascii():
        raise ValueError(f"invalid parameter name {name!r} (1..16 ASCII characters)")
    return clean


def _decode_id(param_id) -> str:
    if isinstance(param_id, bytes):
        param_id = param_id.decode("ascii", errors="replace")
    return param_id.rstrip("\x00")


def param_from_message(msg: Message) -> ParamValue:
    return ParamValue(
        name=_decode_id(msg.param_id),
        value=float(msg.param_value),
        type=msg.param_type,
        index=msg.param_index,
        count=msg.param_count,
    )


def _value_named(name: str) -> Callable[[Message], bool]:
    return lambda m: _decode_id(m.param_id) == name


def read_param(link: VehicleLink, name: str, *, timeout: float = 0.4, tries: int = 6) -> ParamValue:
    """PARAM_REQUEST_READ by name, retried with back-off (``timeout`` s, 1.5 times longer
    per retry, at most 2 s, in vehicle time); raises ParamNotFoundError without an answer."""
    name = normalize_name(name)
    backoff = link.backoff(timeout, max(2.0, timeout), max(1, tries))
    for _ in range(max(1, tries)):
        link.mav.param_request_read_send(link.target_system, link.target_component, name.encode("ascii"), -1)
        msg = link.recv("PARAM_VALUE", timeout=backoff.next(), condition=_value_named(name), through_stalls=True)
        if msg is not None:
            return param_from_message(msg)
    raise ParamNotFoundError(f"vehicle did not return parameter {name} (unknown name?) after {tries} requests")


def get_params(link: VehicleLink, names: Iterable[str], **kw) -> dict[str, float]:
    """{NAME: value} for each name, in the order given."""
    return {p.name: p.value for p in (read_param(link, n, **kw) for n in names)}


def values_match(requested: float, actual: float, param_type: int) -> bool:
    """Whether an echoed value equals the requested one as the vehicle stores it."""
    if param_type in INTEGER_TYPES:
        return float(requested).is_integer() and int(requested) == int(round(actual))
    return to_float32(requested) == to_float32(actual)


def set_param(
    link: VehicleLink,
    name: str,
    value: float,
    *,
    param_type: int | None = None,
    timeout: float = 0.4,
    tries: int = 6,
) -> float:
    """PARAM_SET and wait for the PARAM_VALUE echo; returns the echoed value.

    Without ``param_type`` the parameter is read first (to learn its type and
    confirm it exists). Raises ParamRefusedError if the echo differs.
    """
    name = normalize_name(name)
    value = float(value)
    if param_type is None:
        param_type = read_param(link, name, timeout=timeout, tries=tries).type
    link.drain()
    mismatch: float | None = None
    backoff = link.backoff(timeout, max(2.0, timeout), max(1, tries))
    for _ in range(max(1, tries)):
        link.mav.param_set_send(link.target_system, link.target_component, name.encode("ascii"), value, param_type)
        end = time.monotonic() + backoff.next()
        while True:
            remaining = end - time.monotonic()
            if remaining <= 0:
                break
            msg = link.recv("PARAM_VALUE", timeout=remaining, condition=_value_named(name), through_stalls=True)
            if msg is None:
                break
            echoed = float(msg.param_value)
            if values_match(value, echoed, param_type):
                return echoed
            mismatch = echoed  # maybe stale; keep waiting for the real echo
        if mismatch is not None:
            raise ParamRefusedError(name, value, mismatch)
    raise ParamError(f"no PARAM_VALUE echo for {name} after {tries} PARAM_SET tries")


def fetch_all_params(
    link: VehicleLink,
    *,
    timeout: float = 60.0,
    idle: float = 0.4,
    batch: int = 64,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, float]:
    """PARAM_REQUEST_LIST, then PARAM_REQUEST_READ by index for the gaps.

    After ``idle`` wall s without a PARAM_VALUE, up to ``batch`` missing indices are asked
    for at once; a round that brought nothing makes the next wait 1.5 times longer (at most
    2 s). Duplicates and by-name answers do not count. Returns {NAME: value} sorted by name
    once param_count values are in; ParamError after ``timeout`` wall s.
    """
    started = time.monotonic()
    by_index: dict[int, ParamValue] = {}
    count: int | None = None
    list_requests = 1
    link.drain()
    link.mav.param_request_list_send(link.target_system, link.target_component)
    last_rx = time.monotonic()
    idle = link.backoff(idle, 2.0).first  # in vehicle time, like every retry
    wait = idle
    got_at_last_round = 0
    while count is None or len(by_index) < count:
        now = time.monotonic()
        if now - started > timeout:
            got = f"{len(by_index)}/{count}" if count is not None else "0"
            raise ParamTimeoutError(f"parameter download incomplete after {timeout:g} s ({got})")
        msg = link.recv("PARAM_VALUE", timeout=min(0.2, idle))
        if msg is not None:
            param = param_from_message(msg)
            if param.count > 0:
                count = param.count
            if param.index != NO_INDEX and param.index < param.count:
                if param.index not in by_index and progress:
                    progress(len(by_index) + 1, param.count)
                by_index[param.index] = param
            last_rx = time.monotonic()
            continue
        if time.monotonic() - last_rx < wait:
            continue
        last_rx = time.monotonic()
        wait = idle if len(by_index) > got_at_last_round else min(wait * 1.5, max(2.0, idle))
        got_at_last_round = len(by_index)
        if count is None:
            if list_requests >= LIST_REQUESTS:
                raise ParamError(f"vehicle sent no PARAM_VALUE after {LIST_REQUESTS} PARAM_REQUEST_LIST")
            list_requests += 1
            link.mav.param_request_list_send(link.target_system, link.target_component)
            continue
        missing = [i for i in range(count) if i not in by_index][:batch]
        for index in missing:
            link.mav.param_request_read_send(link.target_system, link.target_component, b"", index)
    # Later copies of a name (after a re-index) win over earlier ones.
    values = {p.name: p.value for _, p in sorted(by_index.items())}
    return dict(sorted(values.items()))


def format_param_file(params: Mapping[str, float]) -> str:
    """``NAME VALUE`` lines sorted by name."""
    return format_params(params)


def save_param_file(path: str | Path, params: Mapping[str, float]) -> None:
    """Write ``params`` as a ``NAME VALUE`` file sorted by name."""
    Path(path).write_text(format_param_file(params), encoding="utf-8")


def parse_param_file(text: str, *, path: str = "<string>") -> dict[str, float]:
    """Parse ``NAME VALUE`` (or ``NAME,VALUE``) lines; ``#`` starts a comment."""
    params: dict[str, float] = {}
    for lineno, name, value in iter_pairs(text.splitlines(), path=path):
        try:
            params[normalize_name(name)] = float(value)
        except ValueError as exc:
            raise ParamFileError(f"{path}:{lineno}: {exc}") from None
    return params


def load_param_file(path: str | Path) -> dict[str, float]:
    """Read a ``NAME VALUE`` parameter file into ``{NAME: value}``."""
    path = Path(path)
    return parse_param_file(path.read_text(encoding="utf-8"), path=str(path))
