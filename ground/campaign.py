"""Campaign files: many scenario runs from a grid or seeded random draws, and their statistics.

Owns: the frozen Campaign schema and its strict loading (configs/campaigns/README.md;
unknown keys are errors naming file and key, scenario paths resolve against the
campaign file), expanding it into runs (each a JSON-able ``params`` dict with a
stable ``run_id``), applying a run's params to its base Scenario, judging a run
(its scenario's expectations, when asked, plus the campaign's ``success``), and
the per-cell statistics of finished runs (N, success rate with its Wilson 95 %
interval, median and p95 IAE per axis, p95 max horizontal error, crashes, the
most common failure).

Times in seconds, IAE in m s / rad s, errors in m / rad (mqshared/names.py UNITS).
Must not: fly anything, start processes or write files (ground/campaign_run.py does).
"""
from __future__ import annotations

import hashlib
import itertools
import json
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np

from ground.fdi_report import judge_fdi
from ground.scenario import (AxisValues, Expectations, FaultEvent, PlantChange, Scenario, judge, judge_estimate,
                            load_scenario)
from mqshared.metrics import wilson_interval
from mqshared.resources import controller_variants
from mqshared.names import AXES, HORIZONTAL_AXES
from mqshared.strict_yaml import ConfigError, load_file

# PX4's failure tests' verdict: no crash, the mission completed, max horizontal error < 5 m.
# Expectations a run's report.json cannot answer (they need the tlog): scenario files only.
_PER_SCENARIO_ONLY = ("landed_and_disarmed", "max_error_from_s")
DEFAULT_SUCCESS = Expectations(no_crash=True, mission_completed=True, max_error=AxisValues(x=5.0, y=5.0))
Controller = str      # a controller or a bundled variant (mqshared/resources.py controller_variants)


@dataclass(frozen=True)
class Grid:
    """Each axis is a list; the runs are the product of the non-empty ones (empty = the scenario's own)."""

    seed: tuple[int, ...] = field(default=(), metadata={"min": 0})
    loss_scale: tuple[float, ...] = field(default=(), metadata={"min": 0.0})   # every loss x this, clipped
    fault_time_s: tuple[float, ...] = field(default=(), metadata={"min": 0.0})  # the set's first fault then
    controller: tuple[Controller, ...] = ()
    gains: tuple[str, ...] = ()                                # gains files (controller variants), relative
    estimator: tuple[Literal["ekf", "complementary", "truth"], ...] = ()    # to the campaign file
    model: tuple[Literal["rigid", "paper"], ...] = ()
    fault_model: tuple[Literal["rotor", "box1_literal", "hover_bias"], ...] = ()
    faults: tuple[tuple[FaultEvent, ...], ...] = ()            # fault sets (each replaces the scenario's)
    plant_changes: tuple[tuple[PlantChange, ...], ...] = ()


@dataclass(frozen=True)
class Range:
    low: float
    high: float


@dataclass(frozen=True)
class RandomDraws:
    """``runs`` runs drawn from a numpy Generator seeded with ``seed``: floats uniform in their
    range, the others uniformly from their list, each run's noise seed from 0 .. 2**31 - 1."""

    runs: int = field(metadata={"min": 1, "max": 1_000_000})
    seed: int = field(default=0, metadata={"min": 0})
    loss_scale: Range | None = None
    fault_time_s: Range | None = None
    controller: tuple[Controller, ...] = ()
    estimator: tuple[Literal["ekf", "complementary", "truth"], ...] = ()
    model: tuple[Literal["rigid", "paper"], ...] = ()
    faults: tuple[tuple[FaultEvent, ...], ...] = ()


@dataclass(frozen=True)
class Campaign:
    name: str
    scenarios: tuple[str, ...]                  # base scenario files, relative to the campaign file
    description: str = ""
    grid: Grid | None = None
    random: RandomDraws | None = None
    success: Expectations = DEFAULT_SUCCESS     # the same keys as a scenario's expectations
    scenario_expectations: bool = True          # also judge each run by its scenario's own
    heatmap: tuple[str, str] | None = None      # two axes of the success heat map
    source: str = ""


GRID_AXES = ("scenario", "seed", "loss_scale", "fault_time_s", "controller", "gains", "estimator", "model",
             "fault_model", "faults", "plant_changes")


@dataclass(frozen=True)
class Plan:
    campaign: Campaign
    scenarios: dict                 # name -> (Scenario, items)
    runs: tuple[dict, ...]          # {run_id, cell, params}
    axes: tuple[str, ...]           # the params that vary (cells: all but seed and draw)
    base_dir: Path                  # where relative paths in params (gains) start


def load_campaign(path: str | Path) -> Plan:
    """The campaign in ``path`` expanded into runs; ConfigError (one line) for bad input."""
    path = Path(path)
    return plan_campaign(replace(load_file(path, Campaign), source=str(path)), path.parent)


def plan_campaign(c: Campaign, base_dir: Path) -> Plan:
    """``c`` expanded into runs, its scenario files resolved against ``base_dir``."""
    path = c.source or "<campaign>"
    if (c.grid is None) == (c.random is None):
        raise ConfigError(f"{path}: give exactly one of grid and random")
    if not c.scenarios:
        raise ConfigError(f"{path}: scenarios: name at least one scenario file")
    for key in _PER_SCENARIO_ONLY:
        if getattr(c.success, key) != getattr(Expectations(), key):
            raise ConfigError(f"{path}: success: {key} is judged from the flight log, which a campaign "
                              "keeps only for failed runs: state it in the scenario's expectations")
    scenarios = {}
    for rel in c.scenarios:
        scn, items = load_scenario(Path(base_dir) / rel)
        if scn.name in scenarios:
            raise ConfigError(f"{path}: scenarios: two scenarios are named {scn.name!r}")
        scenarios[scn.name] = (scn, items)
    runs = _grid_runs(c, scenarios) if c.grid is not None else _random_runs(c, scenarios)
    varying = tuple(a for a in GRID_AXES + ("draw",) if len({_key(r["params"].get(a)) for r in runs}) > 1)
    if c.heatmap is not None:
        bad = [a for a in c.heatmap if a not in GRID_AXES]
        if bad:
            raise ConfigError(f"{path}: heatmap: {bad[0]!r} is not one of {', '.join(GRID_AXES)}")
    for scn, _ in scenarios.values():
        _check_fault_sets(path, c, scn)
    known = controller_variants()
    block = "grid" if c.grid is not None else "random"
    for i, name in enumerate(getattr(c, block).controller):
        if name not in known:
            raise ConfigError(f"{path}: {block}.controller[{i}]: {name!r} is not one of {', '.join(known)}")
    for gains in (c.grid.gains if c.grid is not None else ()):
        if not (Path(base_dir) / gains).is_file():
            raise ConfigError(f"{path}: grid.gains: {gains}: file not found (relative to the campaign file)")
    cell_axes = [a for a in varying if a not in ("seed", "draw") and not _continuous(c, a)]
    runs = tuple({**r, "cell": cell_label(r["params"], cell_axes)} for r in runs)
    return Plan(c, scenarios, runs, varying, Path(base_dir))


def _key(value):
    return json.dumps(value, sort_keys=True)


def _continuous(c: Campaign, axis: str) -> bool:
    return c.random is not None and axis in ("loss_scale", "fault_time_s")


def _check_fault_sets(path, c: Campaign, scn: Scenario) -> None:
    axes = c.grid if c.grid is not None else c.random
    has_faults = bool(scn.faults) or bool(axes.faults)
    scaled = (c.grid.loss_scale if c.grid is not None else c.random.loss_scale)
    timed = (c.grid.fault_time_s if c.grid is not None else c.random.fault_time_s)
    if (scaled or timed) and not has_faults:
        raise ConfigError(f"{path}: loss_scale / fault_time_s need faults: scenario {scn.name} has none "
                          "and the campaign gives no fault sets")


def fault_set_label(faults, timed: bool = True) -> str:
    """e.g. 'm1=0.95 m2=0.95 m5=0.5 @15' (motor = loss, at the set's first time unless not ``timed``)."""
    if not faults:
        return "none"
    t0 = min(f["t_s"] for f in faults)
    return " ".join(f"m{f['motor']}={f['loss']:g}" for f in faults) + (f" @{t0:g}" if timed else "")


def plant_label(changes) -> str:
    return " ".join(f"x{c['mass_scale']:g}/{c['inertia_scale']:g}@{c['t_s']:g}" for c in changes) or "none"


def _params(scenario: str, **values) -> dict:
    p = {"scenario": scenario}
    for k, v in values.items():
        if v is None:
            continue
        if k == "faults":
            v = [{"t_s": f.t_s, "motor": f.motor, "loss": f.loss} for f in v]
        elif k == "plant_changes":
            v = [{"t_s": x.t_s, "mass_scale": x.mass_scale, "inertia_scale": x.inertia_scale} for x in v]
        p[k] = v
    return p


def _with_id(params: dict) -> dict:
    digest = hashlib.sha1(_key(params).encode()).hexdigest()[:16]
    return {"run_id": digest, "params": params}


def _grid_runs(c: Campaign, scenarios: dict) -> list[dict]:
    g = c.grid
    lists = {a: getattr(g, a) for a in GRID_AXES[1:] if getattr(g, a)}
    names = list(lists)
    runs = []
    for name in scenarios:
        for combo in itertools.product(*(lists[a] for a in names)):
            runs.append(_with_id(_params(name, **dict(zip(names, combo)))))
    return runs


def _random_runs(c: Campaign, scenarios: dict) -> list[dict]:
    r = c.random
    rng = np.random.default_rng(r.seed)
    names = list(scenarios)
    runs = []
    for i in range(r.runs):
        values = {"draw": i, "seed": int(rng.integers(0, 2**31 - 1))}
        for axis in ("loss_scale", "fault_time_s"):
            rng_range = getattr(r, axis)
            if rng_range is not None:
                values[axis] = float(rng.uniform(rng_range.low, rng_range.high))
        for axis in ("controller", "estimator", "model", "faults"):
            choices = getattr(r, axis)
            if choices:
                values[axis] = choices[int(rng.integers(0, len(choices)))]
        name = names[int(rng.integers(0, len(names)))]
        runs.append(_with_id(_params(name, **values)))
    return runs


def cell_label(params: dict, axes) -> str:
    """The cell a run belongs to: its values of the campaign's discrete varying axes."""
    parts = []
    for a in axes:
        v = params.get(a)
        if a == "faults":             # with fault_time_s given, the set's own time is not the one flown
            v = fault_set_label(v or [], timed="fault_time_s" not in params)
        elif a == "plant_changes":
            v = plant_label(v or [])
        parts.append(f"{a}={v}")
    return ", ".join(parts) or "all"


def apply_params(scn: Scenario, params: dict, base_dir: Path = Path(".")) -> Scenario:
    """The base scenario with one run's params: fault set, then time shift, then loss scale;
    a gains file is relative to ``base_dir`` (the campaign file's)."""
    faults = scn.faults
    if "faults" in params:
        faults = tuple(FaultEvent(**f) for f in params["faults"])
    if "fault_time_s" in params and faults:
        shift = params["fault_time_s"] - min(f.t_s for f in faults)
        faults = tuple(replace(f, t_s=f.t_s + shift) for f in faults)
    if "loss_scale" in params:
        faults = tuple(replace(f, loss=min(1.0, max(0.0, f.loss * params["loss_scale"]))) for f in faults)
    changes = scn.plant_changes
    if "plant_changes" in params:
        changes = tuple(PlantChange(**x) for x in params["plant_changes"])
    chosen = {k: params[k] for k in ("seed", "controller", "estimator", "model", "fault_model") if k in params}
    if "controller" in params:          # a variant is its controller flown with its gains file
        kind, gains = controller_variants()[params["controller"]]
        chosen["controller"] = kind
        if params["controller"] != kind:
            chosen["gains"] = str(gains)
    if "gains" in params:
        chosen["gains"] = str((Path(base_dir) / params["gains"]).resolve())
    return replace(scn, faults=faults, plant_changes=changes, **chosen)


def verdict(campaign: Campaign, report: dict) -> tuple[bool, str | None, list[dict]]:
    """(passed, the first failure's name, every check) of one run's report."""
    checks = list(report["expectations"]) if campaign.scenario_expectations else []
    s = campaign.success
    checks += [{**c, "name": "success." + c["name"]} for c in
               judge(s, report["iae"], report["max_abs_error"], report["crashed"], report["completed"],
                     report.get("max_horizontal_error_m"))
               + judge_fdi(report.get("fdi") or {}, s.fdi_max_delay_s, s.fdi_max_error)
               + judge_estimate(s, report.get("estimate_error_iae"))]
    failed = [c["name"] for c in checks if not c["passed"]]
    if any(name.endswith("no_crash") for name in failed):
        return False, f"crash: {report['crash_reason']}", checks
    return not failed, (failed[0] if failed else None), checks


# ---- statistics -------------------------------------------------------------------------------

def _percentile(values, q: float) -> float | None:
    return float(np.percentile(values, q)) if len(values) else None


def cell_stats(records: list[dict]) -> dict:
    """The statistics of one cell's finished runs (errored runs are counted apart, not in N)."""
    flown = [r for r in records if r.get("error") is None]
    n = len(flown)
    ok = sum(r["passed"] for r in flown)
    low, high = wilson_interval(ok, n)
    out = {"n": n, "successes": ok, "success_rate": ok / n if n else None, "wilson_low": low,
           "wilson_high": high, "errors": len(records) - n, "crashes": sum(r["crashed"] for r in flown)}
    for a in AXES:
        vals = [r["iae"][a] for r in flown]
        out[f"iae_median_{a}"] = _percentile(vals, 50)
        out[f"iae_p95_{a}"] = _percentile(vals, 95)
    horiz = [max(r["max_abs_error"][a] for a in HORIZONTAL_AXES) for r in flown]
    out["max_err_xy_p95_m"] = _percentile(horiz, 95)
    reasons = Counter(r["failure"] for r in records if r.get("failure"))
    out["top_failure"] = f"{reasons.most_common(1)[0][0]} ({reasons.most_common(1)[0][1]})" if reasons else ""
    return out


def summarize(plan: Plan, records: dict) -> list[dict]:
    """One row per cell in plan order: {cell, <cell params>, stats...} over the runs finished."""
    cells: dict[str, list] = {}
    for run in plan.runs:
        rec = records.get(run["run_id"])
        cells.setdefault(run["cell"], [])
        if rec is not None:
            cells[run["cell"]].append(rec)
    return [{"cell": cell, **cell_stats(recs)} for cell, recs in cells.items()]
