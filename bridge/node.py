"""What the body and brain nodes share: the session, liveliness, guarded subscriptions, diagnostics."""

from __future__ import annotations

import gc
import logging
import threading
import time
from collections.abc import Callable

from bridge import codecs
from bridge.codecs import Rejected
from bridge.keys import DIAGNOSTICS, Keys, Topic
from bridge.session import SessionConfig, open_session, publisher_options
from bridge.validation import Rejections

MODES = ("lockstep", "realtime")


def check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    return mode


class Node:
    """Base of BodyNode and BrainNode: owns the Zenoh session and everything declared on it.

    Subclasses implement ``_declare()`` (publishers, subscribers, queryables), ``_loop()`` (the main loop, returning
    when ``self.stopping`` is set) and ``_status()`` (the diagnostic values).
    """

    role = "node"
    peer_role = "node"

    def __init__(self, ns: str, session: SessionConfig, mode: str, diagnostics_period: float) -> None:
        self.keys = Keys(ns)
        self.session_config = session
        self.mode = check_mode(mode)
        self.lockstep = mode == "lockstep"
        self.diagnostics_period = diagnostics_period
        self.log = logging.getLogger(f"lookreach.bridge.{self.role}")
        self.rejections = Rejections(self.log)
        self.stopping = threading.Event()
        self.session = None
        self._declared: list = []
        self._peer_present = False
        self._peer_seen = False

    # ---- life cycle --------------------------------------------------------------------------------------------------

    def run(self) -> int:
        """Open the session, run the main loop until :meth:`stop` (or its own end), close everything."""
        self.session = open_session(self.session_config)
        try:
            self._declare_common()
            self._declare()
            codecs.warm_up()  # here, not in the diagnostics thread's first publish in the middle of the loop
            diag = threading.Thread(target=self._diagnostics_loop, name=f"{self.role}-diagnostics", daemon=True)
            diag.start()
            # Everything imported and built so far lives as long as the process: keep it out of the cyclic garbage
            # collector, which otherwise re-scans it for every few thousand message objects (~10 % of a lockstep
            # period's CPU).
            gc.freeze()
            self.log.info(
                "%s node up: ns=%s mode=%s listen=%s connect=%s",
                self.role,
                self.keys.ns,
                self.mode,
                list(self.session_config.listen),
                list(self.session_config.connect),
            )
            return self._loop()
        finally:
            self.stopping.set()
            self._before_close()
            for entity in reversed(self._declared):
                try:
                    entity.undeclare()
                except Exception:  # already gone with the session; nothing to do
                    pass
            self.session.close()
            self.log.info("%s node closed", self.role)

    def stop(self) -> None:
        self.stopping.set()
        self._wake()

    def _wake(self) -> None:
        """Wake the main loop (subclasses waiting on a condition override this)."""

    def _before_close(self) -> None:
        """Last words before the session closes (e.g. a zero command)."""

    # ---- declarations ------------------------------------------------------------------------------------------------

    def _declare_common(self) -> None:
        lv = self.session.liveliness()
        self._declared.append(lv.declare_token(self.keys.sub(f"alive/{self.role}")))
        self._declared.append(
            lv.declare_subscriber(self.keys.sub(f"alive/{self.peer_role}"), self._on_liveliness, history=True)
        )
        self.diagnostics_pub = self.publisher(DIAGNOSTICS)

    def publisher(self, topic: Topic, flush: bool = True):
        """Declare a publisher once; ``flush=False``: in lockstep, batched with the next flushing one (session.py)."""
        options = publisher_options(topic, self.lockstep, flush)
        pub = self.session.declare_publisher(self.keys.of(topic), **options)
        self._declared.append(pub)
        return pub

    def subscribe(self, topic: Topic, on_payload: Callable[[bytes, object], None], handler=None):
        """Subscribe with validation: a Rejected from ``on_payload`` (or any bug in it) is counted, never raised.

        With ``handler`` (e.g. a RingChannel) the samples are queued there and the caller pulls them through
        :meth:`guard`; without it ``on_payload`` runs as the subscriber's callback.
        """
        import zenoh

        key = self.keys.of(topic)
        if handler is None:
            # indirect=False: run on Zenoh's receive thread instead of handing each sample to yet another Python
            # thread; the handlers only decode and store, so they are short.
            callback = zenoh.handlers.Callback(self.guard(topic, on_payload), indirect=False)
            sub = self.session.declare_subscriber(key, callback)
        else:
            sub = self.session.declare_subscriber(key, handler)
        self._declared.append(sub)
        return sub

    def guard(self, topic: Topic, on_payload: Callable[[bytes, object], None]) -> Callable[[object], None]:
        import zenoh

        source = topic.suffix

        def on_sample(sample) -> None:
            try:
                if sample.kind != zenoh.SampleKind.PUT:
                    return
                codecs.check_encoding(str(sample.encoding), topic.msgtype)
                on_payload(sample.payload.to_bytes(), sample)
            except Rejected as rej:
                self.rejections.add(source, rej.reason, rej.detail)
            except Exception as err:  # a validation gap must cost one message, not the process
                self.rejections.add(source, "internal_error", repr(err))
                self.log.debug("while handling %s", source, exc_info=True)

        return on_sample

    def serve(self, suffix: str, handler) -> None:
        from bridge.control import serve

        self._declared.append(serve(self.session, self.keys.sub(suffix), handler, self.rejections, suffix))

    def listen(self, suffix: str, handler) -> None:
        """Also take ``serve``'s requests as puts on the same key (no reply)."""
        from bridge.control import listen

        self._declared.append(listen(self.session, self.keys.sub(suffix), handler, self.rejections, suffix))

    # ---- peer presence -----------------------------------------------------------------------------------------------

    def _on_liveliness(self, sample) -> None:
        import zenoh

        present = sample.kind == zenoh.SampleKind.PUT
        self._peer_seen = self._peer_seen or present
        if present != self._peer_present:
            self._peer_present = present
            self.log.info("%s %s", self.peer_role, "appeared" if present else "disappeared")
            self._on_peer(present)

    def _on_peer(self, present: bool) -> None:
        """Called on Zenoh's thread when the other process appears or disappears."""

    @property
    def peer_present(self) -> bool:
        return self._peer_present

    # ---- diagnostics -------------------------------------------------------------------------------------------------

    def _status(self) -> dict[str, object]:
        return {}

    def stamp_ns(self) -> int:
        return 0

    def diagnostics(self) -> codecs.Status:
        counts = self.rejections.counts()
        values: dict[str, str] = {"mode": self.mode, f"{self.peer_role}_present": str(self.peer_present).lower()}
        values.update({k: str(v) for k, v in self._status().items()})
        values["rejected_total"] = str(sum(counts.values()))
        values.update({f"rejected/{k}": str(v) for k, v in sorted(counts.items())})
        level = 1 if counts else 0
        message = f"{sum(counts.values())} messages rejected" if counts else "ok"
        return codecs.Status(f"lookreach/{self.role}", level, message, self.keys.ns, values)

    def publish_diagnostics(self) -> None:
        self.diagnostics_pub.put(codecs.encode_diagnostics(self.stamp_ns(), [self.diagnostics()]))

    def _diagnostics_loop(self) -> None:
        while not self.stopping.wait(self.diagnostics_period):
            try:
                self.publish_diagnostics()
            except Exception:  # the session may be closing under us
                if not self.stopping.is_set():
                    self.log.warning("could not publish diagnostics", exc_info=True)
                    time.sleep(self.diagnostics_period)
