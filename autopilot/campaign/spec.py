"""The campaign spec: a TOML file naming the axes and their values; the cases are their product.

```toml
[campaign]
name = "quad-steps"
[params]                 # optional: set for every run
SIM_GPS_NOISE = 0.05
[axes]
plant = ["quadcopter"]
controller = ["pid", "lqr"]
scenario = ["step-xyz"]  # or a mission file: "missions/quad_box_30m.waypoints"
seed = "1..4"            # a list, one integer or an inclusive range "A..B"
SIM_WIND_SPD = [0, 3]    # any parameter of the plant is an axis
```

Everything is checked before anything runs: an unknown plant, controller, scenario, axis or
parameter, a value outside its parameter's range or an empty product raises SpecError with the
line of the offending key and the reason."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import re
import tomllib
from dataclasses import dataclass, field, fields

from autopilot.campaign import scenarios as sc
from autopilot.campaign.mission_end import LIMIT_KEYS

CORE_AXES = ("plant", "controller", "scenario", "seed")
_SEED_RANGE = re.compile(r"^\s*(-?\d+)\s*\.\.\s*(-?\d+)\s*$")
_PARAM_NAME = re.compile(r"^[A-Z][A-Z0-9_]*$")
MAX_CASES = 100_000


class SpecError(ValueError):
    """A spec was refused; `line` is its 1-based line (0 if unknown)."""

    def __init__(self, path: str, line: int, reason: str) -> None:
        self.path, self.line, self.reason = path, line, reason
        super().__init__(f"{path}:{line}: {reason}" if line else f"{path}: {reason}")


@dataclass(frozen=True)
class Case:
    """One run: a point of the product. `params` are (NAME, value) pairs, sorted."""

    plant: str
    controller: str
    scenario: str
    seed: int
    params: tuple[tuple[str, float], ...] = ()
    limits: tuple[tuple[str, float], ...] = ()  # the spec's flight limits (mission_end.LIMIT_KEYS)

    def as_dict(self) -> dict:
        """The fields in declaration order, `params` as a dict; `limits` only when set (so a
        case without them keeps the hash it always had)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["params"] = dict(self.params)
        d["limits"] = dict(self.limits)
        if not self.limits:
            del d["limits"]
        return d

    @property
    def key(self) -> str:
        """The hash of the case (what the store keys a run by, with the code's revision)."""
        return case_hash(self.as_dict())


def case_hash(case: dict) -> str:
    canon = json.dumps(
        {**case, "params": {k: float(v) for k, v in sorted(case["params"].items())}},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


@dataclass
class Spec:
    path: str
    name: str
    text_hash: str
    axes: dict[str, list]  # axis -> values, in the file's order
    constants: dict[str, float] = field(default_factory=dict)
    description: str = ""
    limits: dict[str, float] = field(default_factory=dict)  # [campaign] time_limit_s, no_progress_s

    @property
    def param_axes(self) -> list[str]:
        return [a for a in self.axes if a not in CORE_AXES]

    @property
    def cell_axes(self) -> list[str]:
        """Every axis but the seed: the summary's cells."""
        return [a for a in self.axes if a != "seed"]

    def cases(self) -> list[Case]:
        names = list(self.axes)
        out = []
        for combo in itertools.product(*(self.axes[n] for n in names)):
            d = dict(zip(names, combo))
            params = {**self.constants, **{a: float(d[a]) for a in self.param_axes}}
            out.append(
                Case(
                    d["plant"],
                    d["controller"],
                    d["scenario"],
                    int(d["seed"]),
                    tuple(sorted(params.items())),
                    tuple(sorted(self.limits.items())),
                )
            )
        return out


def _line_of(text: str, key: str, section: str | None = None) -> int:
    """The 1-based line where `key =` is written (inside [section] if given), 0 if not found."""
    current = None
    pat = re.compile(rf"^\s*[\"']?{re.escape(key)}[\"']?\s*=")
    for i, ln in enumerate(text.splitlines(), 1):
        s = ln.strip()
        m = re.match(r"^\[\s*([^\]]+?)\s*\]", s)
        if m:
            current = m.group(1)
            if section == current and key == "":
                return i
            continue
        if pat.match(ln) and (section is None or current == section):
            return i
    return 0


def _as_list(v) -> list:
    return list(v) if isinstance(v, list) else [v]


def _seeds(value, err) -> list[int]:
    if isinstance(value, str):
        m = _SEED_RANGE.match(value)
        if not m:
            err('seed: a range is written "A..B" (inclusive), e.g. "1..40"')
        a, b = int(m.group(1)), int(m.group(2))
        if b < a:
            err(f"seed: empty range {value!r} (the end is before the start)")
        return list(range(a, b + 1))
    out = []
    for s in _as_list(value):
        if isinstance(s, bool) or not isinstance(s, int):
            err(f"seed: values must be integers, got {s!r}")
        if not 0 <= s < 2**32:
            err(f"seed: {s} outside 0..2^32-1")
        out.append(s)
    return out


def load_spec(path: str) -> Spec:
    try:
        raw = open(path, "rb").read()
    except OSError as exc:
        raise SpecError(path, 0, f"cannot read: {exc.strerror}") from None
    text = raw.decode("utf-8", errors="replace")
    return parse_spec(text, path)


def parse_spec(text: str, path: str = "<spec>") -> Spec:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise SpecError(path, int(m.group(1)) if m else 0, f"not valid TOML: {exc}") from None

    def err(reason: str, key: str = "", section: str | None = "axes"):
        raise SpecError(path, _line_of(text, key, section) if key else 0, reason)

    for top in doc:
        if top not in ("campaign", "axes", "params"):
            raise SpecError(
                path,
                _line_of(text, "", top),
                f"unknown table [{top}]; a spec has [campaign], [axes] and optionally [params]",
            )
    camp = doc.get("campaign", {})
    limits = {}
    for k in camp:
        if k in LIMIT_KEYS:
            v = camp[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v <= 86400:
                err(f"campaign.{k}: a number of simulated seconds in (0, 86400], got {v!r}", k, "campaign")
            limits[k] = float(v)
        elif k not in ("name", "description"):
            err(
                f"unknown key campaign.{k}; [campaign] takes name, description, {', '.join(LIMIT_KEYS)}",
                k,
                "campaign",
            )
    name = camp.get("name") or os.path.splitext(os.path.basename(path))[0]
    if not isinstance(name, str) or not re.match(r"^[A-Za-z0-9_.-]+$", name):
        err("campaign.name: letters, digits, '_', '-', '.' only", "name", "campaign")
    axes_in = doc.get("axes")
    if not isinstance(axes_in, dict) or not axes_in:
        raise SpecError(path, 0, "no [axes] table: a campaign needs at least plant and scenario")
    for k in axes_in:
        if k not in CORE_AXES and not _PARAM_NAME.match(k):
            err(
                f"unknown axis {k!r}: the axes are {', '.join(CORE_AXES)} and parameter names "
                "(upper case, e.g. SIM_WIND_SPD)",
                k,
            )
    for need in ("plant", "scenario"):
        if need not in axes_in:
            raise SpecError(path, _line_of(text, "", "axes"), f"[axes] needs {need}")
    axes: dict[str, list] = {}
    plants = _as_list(axes_in["plant"])
    for p in plants:
        if p not in sc.plants():
            err(f"plant: unknown plant {p!r}; registered: {', '.join(sc.plants())}", "plant")
    axes["plant"] = plants
    ctrls = _as_list(axes_in.get("controller", "default"))
    for p in plants:
        known = sc.controllers(p)
        for c in ctrls:
            if c not in known:
                err(f"controller: {p} has no controller {c!r}; it has {', '.join(known)}", "controller")
    axes["controller"] = ctrls
    scens = _as_list(axes_in["scenario"])
    for p in plants:
        for s in scens:
            why = sc.check_scenario(p, s)
            if why:
                err(f"scenario: {why}", "scenario")
    axes["scenario"] = scens
    axes["seed"] = _seeds(axes_in.get("seed", [0]), lambda r: err(r, "seed"))
    constants = {}
    params_in = doc.get("params", {})
    for group, where in ((params_in, "params"), ({k: v for k, v in axes_in.items() if k not in CORE_AXES}, "axes")):
        for pname, vals in group.items():
            if not _PARAM_NAME.match(pname):
                err(f"{pname!r} is not a parameter name", pname, where)
            values = _as_list(vals)
            for p in plants:
                spec = sc.param_spec(p, pname)
                if spec is None:
                    err(f"{pname}: {p} has no such parameter", pname, where)
                for v in values:
                    if isinstance(v, bool) or not isinstance(v, (int, float)):
                        err(f"{pname}: values must be numbers, got {v!r}", pname, where)
                    if not spec.min <= v <= spec.max:
                        err(
                            f"{pname}: {v:g} outside its range [{spec.min:g}, {spec.max:g}] {spec.units}".rstrip(),
                            pname,
                            where,
                        )
            for p in plants:
                for c in ctrls:
                    if pname in sc.controller_params(p, c):
                        err(
                            f"{pname}: set by the controller axis ({p} {c}); give it as a controller or "
                            "drop the controller axis",
                            pname,
                            where,
                        )
            if where == "params":
                if len(values) != 1:
                    err(f"{pname}: [params] takes one value; put a list under [axes] to vary it", pname, where)
                constants[pname] = float(values[0])
            else:
                axes[pname] = [float(v) for v in values]
    for k, vals in axes.items():
        if not vals:
            err(f"{k}: no values, so the product is empty", k)
        if len(set(map(str, vals))) != len(vals):
            err(f"{k}: a value is repeated", k)
    n = 1
    for vals in axes.values():
        n *= len(vals)
    if n > MAX_CASES:
        raise SpecError(path, 0, f"{n} runs is more than {MAX_CASES}; split the campaign")
    hashed = {"axes": axes, "constants": constants, **({"limits": limits} if limits else {})}
    text_hash = hashlib.sha256(json.dumps(hashed, sort_keys=True).encode()).hexdigest()[:16]
    return Spec(path, name, text_hash, axes, constants, camp.get("description", ""), limits)
