"""Geodetic <-> local NED conversion shared by sim (GPS), autopilot and ground (IAE).

Owns: a local tangent plane around an origin (lat, lon, alt MSL) on the WGS-84
ellipsoid, accurate to millimetres over the few hundred metres a mission spans.
Angles in degrees at this boundary (MAVLink carries degE7), metres elsewhere;
altitude positive up, NED down = -(alt - alt0).

Must not: import pymavlink, sockets or clocks, or print.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

_A = 6378137.0                      # WGS-84 semi-major axis, m
_E2 = 6.69437999014e-3              # first eccentricity squared


@dataclass(frozen=True)
class GeoOrigin:
    lat_deg: float
    lon_deg: float
    alt_m: float

    @cached_property
    def _radii(self) -> tuple[float, float]:
        """Radii of curvature at the origin (m): computed once, every GPS fix and truth uses them."""
        s = math.sin(math.radians(self.lat_deg))
        d = 1.0 - _E2 * s * s
        r_north = _A * (1.0 - _E2) / d ** 1.5      # meridian radius of curvature
        r_east = _A / math.sqrt(d) * math.cos(math.radians(self.lat_deg))
        return r_north, r_east

    def to_ned(self, lat_deg: float, lon_deg: float, alt_m: float) -> tuple[float, float, float]:
        r_north, r_east = self._radii
        return (
            math.radians(lat_deg - self.lat_deg) * r_north,
            math.radians(lon_deg - self.lon_deg) * r_east,
            -(alt_m - self.alt_m),
        )

    def to_geodetic(self, n_m: float, e_m: float, d_m: float) -> tuple[float, float, float]:
        r_north, r_east = self._radii
        return (
            self.lat_deg + math.degrees(n_m / r_north),
            self.lon_deg + math.degrees(e_m / r_east),
            self.alt_m - d_m,
        )
