# Task 4 with a landing (issue 11's relaxed hover): take off to 3 m, hold over home, land.
# 0-5 s climb at 0.6 m/s, hold 40 s (the scenario removes rotors 1 and 3 at 30 s sim time),
# then land here and disarm. Yaw reference 0.2 rad (ignored once the vehicle spins).
description: "Task 4 with a landing: hover at 3 m over home, then land"
takeoff: {alt_m: 3.0, climb_speed_m_s: 0.6, yaw_deg: 11.459155902616464}
waypoints:
  - {north_m: 0.0, east_m: 0.0, alt_m: 3.0, hold_s: 40.0}
land: true
