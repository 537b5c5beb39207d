"""Stopwatches for the notebooks' timings: `timed` (one call) and `best_of` (the least disturbed of several).

A notebook that compares two ways of computing the same thing prints what it measured on the machine it
runs on, never a figure typed into its prose. One call (`timed`) is enough for a slow loop timed once;
for a fast call, the best of a few (`best_of`) is the run least disturbed by the other work of the
machine (the mean would add the pauses of whatever else runs).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

__all__ = ["best_of", "timed"]


def _callable(function):
    if not callable(function):
        raise TypeError(
            f"function must be callable (e.g. lambda: f(x)), got {type(function).__name__}"
        )


def timed(function: Callable[[], Any]) -> tuple[Any, float]:
    """Call ``function()`` once and say how long it took.

    Parameters
    ----------
    function : callable
        Called with no argument (wrap a call with arguments in a ``lambda``).

    Returns
    -------
    result : object
        What ``function()`` returned.
    seconds : float
        The wall-clock time of the call (``time.perf_counter``).

    Raises
    ------
    TypeError
        If ``function`` is not callable.

    Examples
    --------
    >>> result, seconds = timed(lambda: time.sleep(0.01) or "done")
    >>> result, seconds >= 0.01
    ('done', True)
    """
    _callable(function)
    start = time.perf_counter()
    result = function()
    return result, time.perf_counter() - start


def best_of(function: Callable[[], Any], repeat: int = 5) -> float:
    """The shortest time, in seconds, of ``repeat`` calls of ``function()``.

    Parameters
    ----------
    function : callable
        Called ``repeat`` times with no argument; what it returns is dropped.
    repeat : int, default 5
        How many calls (at least 1).

    Returns
    -------
    float
        The wall-clock time of the fastest call (``time.perf_counter``), in seconds.

    Raises
    ------
    TypeError
        If ``function`` is not callable.
    ValueError
        If ``repeat`` is not a whole number of at least 1.

    Notes
    -----
    The best of ``repeat`` rather than their mean: every disturbance (another process, the garbage
    collector, a cold cache) only adds time, so the shortest run is the nearest to the cost of the
    call itself (``timeit``'s advice too).

    Examples
    --------
    >>> calls = []
    >>> seconds = best_of(lambda: calls.append(time.sleep(0.005)), repeat=3)
    >>> len(calls), seconds >= 0.005
    (3, True)
    """
    _callable(function)
    if isinstance(repeat, bool) or int(repeat) != repeat or repeat < 1:
        raise ValueError(f"repeat must be a whole number of at least 1, got {repeat!r}")
    best = float("inf")
    for _ in range(int(repeat)):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best
