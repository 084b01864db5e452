"""The scenario's fault_model: what the paper's Box 1 does to Task 1 when applied literally (issue 12).

In-process flights on exact state (tests/closed_loop.py), AT2FBC on the rigid plant.
"""
import closed_loop as cl


def test_literal_box1_faults_leave_task1_within_one_percent_of_healthy():
    healthy = cl.fly("at2fbc").iae()
    literal = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, fault_model="box1_literal").iae()
    physical = cl.fly("at2fbc", faults=cl.TASK1_FAULTS).iae()
    for axis in cl.AXES:
        assert abs(literal[axis] - healthy[axis]) <= 0.01 * healthy[axis], axis
    assert physical["x"] > 1.3 * healthy["x"] and physical["z"] > 2.0 * healthy["z"]   # the real faults show


def test_hover_bias_is_a_constant_offset_that_the_integrating_controller_absorbs():
    healthy = cl.fly("at2fbc").iae()
    biased = cl.fly("at2fbc", faults=cl.TASK1_FAULTS, fault_model="hover_bias").iae()
    assert biased["z"] > 1.3 * healthy["z"] and biased["psi"] > 1.3 * healthy["psi"]
    assert abs(biased["x"] - healthy["x"]) < 0.05 * healthy["x"]
