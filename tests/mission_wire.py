"""Mission items as they arrive over MAVLink (float32 params and z), for tests that hand a mission
to the commander directly. Not a test module."""
import dataclasses

import numpy as np


def wire_items(items):
    f32 = np.float32
    return tuple(dataclasses.replace(it, param1=float(f32(it.param1)), param2=float(f32(it.param2)),
                                     param3=float(f32(it.param3)), param4=float(f32(it.param4)),
                                     z=float(f32(it.z))) for it in items)
