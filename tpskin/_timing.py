"""Interrupting a block that runs too long: a check's case (`tpskin.checks`), a student's cell
(`tpskin.student`)."""

import signal
import threading
from contextlib import contextmanager


@contextmanager
def time_limit(seconds, error):
    """Raise ``error()`` inside the block once it has run ``seconds`` (a POSIX alarm).

    Only in the main thread on POSIX (where signals are delivered); elsewhere the block has no limit.
    """
    usable = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    if not usable:
        yield
        return

    def on_alarm(signum, frame):
        raise error()

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
