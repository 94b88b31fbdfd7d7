"""SIGTERM (batch schedulers, ``timeout``) handled like Ctrl-C."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator


class Stop:
    """A signal handler that raises KeyboardInterrupt, and a stop that sticks.

    Should the KeyboardInterrupt be swallowed where Python cannot raise (a finalizer, a C
    callback), :attr:`requested` lets the caller stop at its next check.
    """

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum, frame):
        self.requested = True
        raise KeyboardInterrupt


@contextlib.contextmanager
def stop_on_signals() -> Iterator[Stop]:
    """Within the block, SIGTERM and SIGINT raise KeyboardInterrupt (see :class:`Stop`).

    Signals the process ignores stay ignored (``nohup``, a background job's SIGINT), and
    outside the main thread, where Python cannot set handlers, nothing changes.  The
    previous handlers are restored on leaving.
    """
    stop = Stop()
    main_thread = threading.current_thread() is threading.main_thread()
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)
                if main_thread and signal.getsignal(sig) is not signal.SIG_IGN}
    try:
        yield stop
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
