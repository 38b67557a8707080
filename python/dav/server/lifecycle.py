"""What the server's parts share in their life: ``with part:`` starts and stops it, and a
worker is a part that is one named daemon thread."""

from __future__ import annotations

import threading


class Running:
    """``with part:`` calls ``start()`` and, at the end, ``stop()``."""

    def start(self):
        raise NotImplementedError

    def stop(self) -> None:
        raise NotImplementedError

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


class Worker(Running):
    """A daemon thread named ``thread_name`` running :meth:`run` until :meth:`stop` sets
    :attr:`stopping` (which ``run`` watches)."""

    thread_name = "worker"

    def __init__(self) -> None:
        self.stopping = threading.Event()
        self._thread: threading.Thread | None = None

    def run(self) -> None:
        raise NotImplementedError

    def start(self) -> Worker:
        self._thread = threading.Thread(target=self.run, name=self.thread_name, daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self.stopping.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
