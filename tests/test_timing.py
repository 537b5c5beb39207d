"""`tpskin.timing`: the notebooks' stopwatches measure the calls they are given."""

import time

import pytest

from tpskin.timing import best_of, timed


def test_timed_returns_the_result_and_at_least_the_time_slept():
    result, seconds = timed(lambda: time.sleep(0.02) or 42)
    assert result == 42
    assert 0.02 <= seconds < 2.0


def test_best_of_calls_repeat_times_and_keeps_the_shortest():
    pauses = iter([0.15, 0.02, 0.09])  # the second call is the shortest
    calls = []

    def uneven():
        pause = next(pauses)
        calls.append(pause)
        time.sleep(pause)

    seconds = best_of(uneven, repeat=3)
    assert calls == [0.15, 0.02, 0.09]
    # the shortest, not the mean (0.087) nor the first; wide apart, so that a sleep that oversleeps
    # on a busy machine (tests run two at a time) cannot pass for another
    assert 0.02 <= seconds < 0.08


def test_best_of_defaults_to_five_calls():
    calls = []
    best_of(lambda: calls.append(1))
    assert len(calls) == 5


@pytest.mark.parametrize("repeat", [0, -1, 2.5, True, "3"])
def test_best_of_refuses_a_bad_repeat(repeat):
    with pytest.raises((ValueError, TypeError), match="repeat must be|not supported"):
        best_of(lambda: None, repeat=repeat)


@pytest.mark.parametrize("stopwatch", [timed, best_of])
def test_a_value_instead_of_a_function_is_refused(stopwatch):
    with pytest.raises(TypeError, match="function must be callable"):
        stopwatch(sum([1, 2]))
