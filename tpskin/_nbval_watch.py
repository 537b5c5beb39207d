"""A pytest plugin for the grader's nbval runs: a cell that kills its kernel is seen at once.

nbval waits for a cell's reply for the whole cell limit (``--nbval-cell-timeout``, 60 s by default in
``tpskin grade``) even when the kernel has died (``os._exit``, a segmentation fault, the memory
limit): a dead kernel never replies. Here the wait is cut into short slices and the kernel's process is
looked at between them; when it has gone, the cell fails at once with "Kernel dead ...", which the
grader reads as a cell that killed the kernel (`tpskin.grading`), as it reads nbval's own message when
the next cell starts. The cell limit itself is unchanged.

The plugin runs in pytest's process, never in the student's kernel; ``tpskin grade`` names it with
``-p tpskin._nbval_watch`` (pytest's plugin autoloading is off there).
"""

import time
from queue import Empty

#: seconds between two looks at the kernel's process while a cell runs
POLL = 0.5


def pytest_configure(config):
    from nbval.kernel import RunningKernel

    if getattr(RunningKernel.await_reply, "_tpskin_watch", False):
        return
    original = RunningKernel.await_reply

    def await_reply(self, msg_id, timeout=None):
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = POLL if deadline is None else max(0.0, min(POLL, deadline - time.monotonic()))
            try:
                return original(self, msg_id, timeout=left)
            except Empty:
                if deadline is not None and time.monotonic() >= deadline:
                    raise
                if not self.is_alive():
                    raise RuntimeError(
                        "Kernel dead while the cell ran (the cell killed it)"
                    ) from None

    await_reply._tpskin_watch = True
    RunningKernel.await_reply = await_reply
