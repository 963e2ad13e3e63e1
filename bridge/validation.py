"""Counting and logging of rejected messages: every rejection is counted by key and reason; logs are rate-limited so
that a flood of garbage cannot flood the log (or slow the node down) as well."""

from __future__ import annotations

import logging
import threading
import time
from collections import Counter

LOG_INTERVAL = 2.0  # s between two log lines for the same (key, reason)


class Rejections:
    """Thread-safe counter of rejected messages, keyed ``"<key suffix>:<reason>"``."""

    def __init__(self, log: logging.Logger, log_interval: float = LOG_INTERVAL) -> None:
        self._log = log
        self._interval = log_interval
        self._lock = threading.Lock()
        self._counts: Counter[str] = Counter()
        self._last_log: dict[str, float] = {}
        self._suppressed: Counter[str] = Counter()

    def add(self, source: str, reason: str, detail: str = "") -> None:
        name = f"{source}:{reason}"
        now = time.monotonic()
        with self._lock:
            self._counts[name] += 1
            last = self._last_log.get(name)
            if last is not None and now - last < self._interval:
                self._suppressed[name] += 1
                return
            self._last_log[name] = now
            suppressed = self._suppressed.pop(name, 0)
        more = f" (+{suppressed} more since the last report)" if suppressed else ""
        self._log.warning("rejected %s: %s %s%s", source, reason, detail[:200], more)

    def counts(self) -> dict[str, int]:
        with self._lock:
            return dict(self._counts)
