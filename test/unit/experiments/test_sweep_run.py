"""Running a sweep's tasks: a command latency delays the controller's answers by whole states."""
from panda_sim.experiments import sweep_run


def test_a_latency_delays_the_answers_by_whole_states():
    delayed = sweep_run.DelayedController(lambda snap: snap, 2)
    assert [delayed(i) for i in range(5)] == [None, None, 0, 1, 2]
