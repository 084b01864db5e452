"""mq-autopilot: command line of the vehicle program (python -m autopilot).

Owns: parsing arguments into VehicleSettings and endpoints, and turning user
mistakes (a bad file, an unknown name, a malformed address) into one line on
stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys

from autopilot.control import CONTROLLERS
from autopilot.estimation import DEFAULT_ESTIMATOR, ESTIMATORS
from mqshared.mavlink_ids import AUTOPILOT_GCS_PORT, GCS_PORT, HIL_PORT, LOOPBACK, parse_endpoint
from mqshared.strict_yaml import ConfigError


class _Parser(argparse.ArgumentParser):
    """argparse that reports a mistake as one line (main prints it) instead of usage + exit."""

    def error(self, message: str):
        raise ValueError(f"{message} (see {self.prog} --help)")


def parser() -> argparse.ArgumentParser:
    """The vehicle's options (also the in-process harness's, mqharness/run.py)."""
    p = _Parser(prog="mq-autopilot", description=(
        "The modified-quadrotor autopilot: flies the sim over the HIL link in lockstep and "
        "serves MAVLink ground tools."))
    p.add_argument("--hil", default=f"{LOOPBACK}:{HIL_PORT}", help="the sim's HIL address (HOST:PORT)")
    p.add_argument("--gcs", default=f"{LOOPBACK}:{GCS_PORT}", help="where telemetry goes (HOST:PORT)")
    p.add_argument("--gcs-listen", default=f"{LOOPBACK}:{AUTOPILOT_GCS_PORT}",
                   help="where ground tools reach the vehicle (HOST:PORT; port 0: any free one, "
                        "ground tools learn it from the telemetry's source)")
    p.add_argument("--controller", default="at2fbc", choices=CONTROLLERS)
    p.add_argument("--estimator", default=DEFAULT_ESTIMATOR, choices=ESTIMATORS,
                   help="ekf: the error-state EKF on the sensors (default); complementary: the earlier "
                        "cascade, a baseline; truth: HIL_STATE_QUATERNION")
    p.add_argument("--rate", type=float, default=250.0, help="control rate in sim Hz (default 250)")
    p.add_argument("--airframe", help="nominal airframe YAML (default configs/autopilot/nominal_airframe.yaml)")
    p.add_argument("--gains", help="controller gains YAML (default configs/controllers/<controller>.yaml)")
    p.add_argument("--flight", help="flight-logic parameters YAML (default configs/autopilot/flight.yaml)")
    p.add_argument("--estimator-config", help="estimator tuning YAML (default configs/autopilot/estimator.yaml)")
    p.add_argument("--ftc", action="store_true",
                   help="active fault tolerance: fast gains while healthy, fault-tolerant gains, effectiveness-aware "
                        "allocation and a landing when hover is infeasible (default: the rotor-effectiveness "
                        "estimate is only reported)")
    p.add_argument("--healthy-gains", help="with --ftc: the gains flown while every rotor is healthy "
                                           "(default configs/controllers/<controller>_fast.yaml if it exists)")
    p.add_argument("--autostart-at", type=float, metavar="S",
                   help="arm and start the uploaded mission at this sim time (scenario runs)")
    return p


def settings_from_args(args):
    """VehicleSettings for parsed options (ConfigError / ValueError for bad input)."""
    from autopilot.settings import load_settings

    return load_settings(args.controller, args.estimator, airframe=args.airframe, gains=args.gains,
                         flight=args.flight, estimator_config=args.estimator_config,
                         rate_hz=args.rate, autostart_at_s=args.autostart_at, ftc=args.ftc,
                         healthy_gains=args.healthy_gains)


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:          # Ctrl-C before the I/O loop took over the signal
        print("mq-autopilot: interrupted", file=sys.stderr)
        return 130


def _main(argv: list[str] | None) -> int:
    try:
        args = parser().parse_args(argv)
        from autopilot.app import run

        settings = settings_from_args(args)
        hil, gcs = parse_endpoint(args.hil), parse_endpoint(args.gcs)
        listen = parse_endpoint(args.gcs_listen, listen=True)
    except (ConfigError, ValueError) as exc:
        print(f"mq-autopilot: {exc}", file=sys.stderr)
        return 2
    return run(settings, hil, gcs, listen)


if __name__ == "__main__":
    sys.exit(main())
