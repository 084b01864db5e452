"""The report's ``fdi`` block: how well the vehicle found its rotor faults (issue 10).

Owns: per rotor 1..6, from one FlightLog (pure, no I/O):
- ``beta``: the true loss at the end of the log (the sim's SIM_MOTn_LOSS changes;
  0 if it never changed) and ``fault_t_s``: when it first changed, after t0;
- ``beta_hat``: 1 - the vehicle's last MOTn_EFF estimate (NAMED_VALUE_FLOAT);
- ``detection_delay_s``: from the fault to the vehicle's first STATUSTEXT
  ``Motor <n> lost`` or ``Motor <n> degraded`` (None: never said);
- ``time_to_0_05_s``: from the fault until |beta_hat - beta| < 0.05 for good
  (None: never, or not before the log ends);
- ``false_alarms``: decisions about the rotor while it had no fault (before its
  fault, or at all if it had none).
Times are seconds of sim time; t0 is the mission start.
"""
from __future__ import annotations

import re

import numpy as np

from ground.flightlog import FlightLog

_DECISION = re.compile(r"^Motor ([1-6]) (lost|degraded)\b")
TOLERANCE = 0.05


def fdi_block(log: FlightLog, t0_s: float) -> dict:
    decisions = [(t, int(m.group(1))) for t, text in log.events if (m := _DECISION.match(text))]
    out = {}
    for motor in range(1, 7):
        changes = [(t, b) for t, m, b in log.losses if m == motor and t >= t0_s - 1e-9]
        faults = [(t, b) for t, b in changes if b > 0.0]
        beta = changes[-1][1] if changes else 0.0
        t_fault = faults[0][0] if faults else None
        mine = [t for t, m in decisions if m == motor]
        entry = {"beta": beta, "fault_t_s": None if t_fault is None else round(t_fault - t0_s, 3),
                 "beta_hat": None, "detection_delay_s": None, "time_to_0_05_s": None,
                 "false_alarms": sum(1 for t in mine if t_fault is None or t < t_fault)}
        k = log.eff[:, motor - 1] if len(log.eff_t_s) else np.zeros(0)
        ok = ~np.isnan(k)
        if ok.any():
            t_eff, beta_hat = log.eff_t_s[ok], 1.0 - k[ok]
            entry["beta_hat"] = round(float(beta_hat[-1]), 4)
            if t_fault is not None:
                after = t_eff >= t_fault
                off = np.nonzero(after & (np.abs(beta_hat - beta) >= TOLERANCE))[0]
                if not off.size:
                    entry["time_to_0_05_s"] = 0.0
                elif off[-1] + 1 < len(t_eff):
                    entry["time_to_0_05_s"] = round(float(t_eff[off[-1] + 1] - t_fault), 3)
        if t_fault is not None:
            later = [t for t in mine if t >= t_fault]
            entry["detection_delay_s"] = round(later[0] - t_fault, 3) if later else None
        out[str(motor)] = entry
    return out


def judge_fdi(block: dict, max_delay_s: float | None, max_error: float | None) -> list[dict]:
    """Checks {name, limit, value, passed} for the scenario's FDI expectations (faulted rotors)."""
    checks = []
    for motor, e in block.items():
        if e["fault_t_s"] is None:
            continue
        if max_delay_s is not None:
            v = e["detection_delay_s"]
            checks.append({"name": f"fdi_max_delay_s.motor{motor}", "limit": max_delay_s, "value": v,
                           "passed": v is not None and v <= max_delay_s})
        if max_error is not None:
            v = None if e["beta_hat"] is None else round(abs(e["beta_hat"] - e["beta"]), 4)
            checks.append({"name": f"fdi_max_error.motor{motor}", "limit": max_error, "value": v,
                           "passed": v is not None and v <= max_error})
    if max_delay_s is not None or max_error is not None:
        alarms = sum(e["false_alarms"] for e in block.values())
        checks.append({"name": "fdi_false_alarms", "limit": 0, "value": alarms, "passed": alarms == 0})
    return checks
