"""Keep the firmware watchdog fed while the host waits for a person (jogging, holding a pose)."""

from __future__ import annotations

import threading

from hsagait.errors import HardwareError
from hsagait.hardware.link import ServoLink


class Keepalive:
    """A thread sending STATUS every ``interval`` s until stopped; a failure ends it.

    Use only around waits for a human: if this process dies the thread dies with it, and the
    watchdog parks the servos as usual.
    """

    def __init__(self, link: ServoLink, interval: float) -> None:
        self.link = link
        self.interval = interval
        self.error: HardwareError | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="servo-keepalive", daemon=True)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                self.link.status()
            except HardwareError as exc:
                self.error = exc
                return

    def __enter__(self) -> Keepalive:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
