"""State estimation: sensors (or ground truth) in, StateEstimate out.

Owns: the estimator interface and the factory. Every estimator has

- ``on_sensor(SensorSample)``  one HIL_SENSOR; call it once per control step, before
  ``estimate()``;
- ``on_gps(GpsSample)``        one HIL_GPS, when it arrives;
- ``on_truth(GroundTruth)``    one HIL_STATE_QUATERNION (only ``truth`` uses it);
- ``estimate() -> StateEstimate | None``  the latest estimate, None before the
  attitude is known; ``estimate().valid`` equals ``ready``;
- ``origin -> GeoOrigin | None``  the local NED origin (HOME_POSITION, the ground
  station's frame), None until set;
- ``ready -> bool``            initialised and currently trustworthy (arming check);
- ``configure(EstimatorConfig)`` new tuning, state kept; ``reset()`` start over.

``make_estimator(name, config)`` builds one: ``"ekf"`` (the default, sensors only:
the error-state EKF, eskf.py), ``"complementary"`` (sensors only: the earlier cascade of
complementary and per-axis filters, kept as a baseline, complementary.py) or
``"truth"`` (HIL_STATE_QUATERNION, the paper's Assumption 3: truth.py). The EKF also
has ``health() -> EstimatorHealth | None`` and ``events() -> list[str]`` (resets and
detections since the last call); the others do not.
Frames: NED world about ``origin``, FRD body, Euler ZYX; SI units.
Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

from typing import Protocol

from autopilot.estimation.config import EstimatorConfig
from autopilot.estimation.complementary import ComplementaryEstimator
from autopilot.estimation.eskf import ErrorStateEkf
from autopilot.estimation.truth import TruthEstimator
from autopilot.topics import GpsSample, GroundTruth, SensorSample, StateEstimate
from mqshared.geo import GeoOrigin

ESTIMATORS = ("ekf", "complementary", "truth")
DEFAULT_ESTIMATOR = "ekf"


class Estimator(Protocol):
    name: str

    @property
    def origin(self) -> GeoOrigin | None: ...

    @property
    def ready(self) -> bool: ...

    def on_sensor(self, sample: SensorSample) -> None: ...

    def on_gps(self, gps: GpsSample) -> None: ...

    def on_truth(self, truth: GroundTruth) -> None: ...

    def estimate(self) -> StateEstimate | None: ...

    def configure(self, config: EstimatorConfig) -> None: ...

    def reset(self) -> None: ...


def make_estimator(name: str, config: EstimatorConfig) -> Estimator:
    """The estimator called ``name``; ValueError (one line) for an unknown name."""
    if name == "ekf":
        return ErrorStateEkf(config)
    if name == "complementary":
        return ComplementaryEstimator(config)
    if name == "truth":
        return TruthEstimator(config)
    raise ValueError(f"unknown estimator {name!r}: expected one of {', '.join(ESTIMATORS)}")


__all__ = ["ESTIMATORS", "DEFAULT_ESTIMATOR", "ComplementaryEstimator", "ErrorStateEkf", "Estimator",
           "EstimatorConfig", "TruthEstimator", "make_estimator"]
