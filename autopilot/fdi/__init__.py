"""Fault detection and isolation: rotor effectiveness, the decision per rotor, hover feasibility.

Start here: ``EffectivenessEstimator`` (effectiveness.py) estimates k_i = 1 - beta_i
from the IMU and the vehicle's own commands; ``RotorDecisions`` (decision.py) turns
it into healthy / degraded / lost per rotor with hysteresis; ``hover_feasibility``
(feasibility.py) asks whether yaw-holding hover is possible with an estimated k.
Pure: no pymavlink, sockets, clocks or files below this package; never prints.
"""
