"""The harness: the only package that hosts the sim and the vehicle in one process.

lockstep.py is the in-process lockstep loop (the same MAVLink bytes as the UDP
pair, no sockets); run.py the program that flies it for ground tools
(``python -m mqharness.run``). The ground never imports this package: it starts
run.py as a program (tests/test_boundaries.py).
"""
