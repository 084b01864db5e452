"""The bundled data files, installed as the package ``mq_configs``.

Owns nothing but the files beside it (airframes/, autopilot/, controllers/, faults/, missions/,
scenarios/, sim/); programs find them through mqshared/resources.py, so a wheel works from any
directory. Files a user names on the command line are read from their own path.
"""
