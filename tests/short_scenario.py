"""The few-second hover scenario the scenario, transport, campaign and view tests fly (YAML text).

Not a test module: one builder, so the tests differ only where they mean to.
"""


def short_scenario(name: str, *, hold_s: float = 1.0, duration_s: float = 4.0, run_s: float = 4.5,
                   estimator: str = "truth", noise: bool = False, seed: int | None = None,
                   start_at_s: float = 0.5, faults=((2.0, 4, 0.2),), extra: str = "") -> str:
    """A takeoff to 1.5 m and a 0.5 m hop north; ``faults`` as (t_s, motor, loss); ``extra`` YAML
    appended as it is (expectations, say)."""
    lines = [
        f"name: {name}",
        "mission:",
        "  takeoff: {alt_m: 1.5, climb_speed_m_s: 1.0, yaw_deg: 0.0}",
        "  waypoints:",
        f"    - {{north_m: 0.5, east_m: 0.0, alt_m: 1.5, speed_m_s: 0.5, hold_s: {hold_s!r}}}",
        "  land: false",
        f"duration_s: {duration_s!r}",
        f"run_s: {run_s!r}",
        f"estimator: {estimator}",
        f"noise: {'true' if noise else 'false'}",
        *([f"seed: {seed}"] if seed is not None else []),
        f"start_at_s: {start_at_s!r}",
        "faults:",
        *[f"  - {{t_s: {t!r}, motor: {m}, loss: {b!r}}}" for t, m, b in faults],
    ]
    return "\n" + "\n".join(lines) + "\n" + extra
