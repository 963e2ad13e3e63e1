"""Ports for listeners chosen per run: free, distinct, and outside the range outgoing connections take theirs from."""

from __future__ import annotations

import socket

from bridge.session import _ephemeral_low, free_port


def test_free_ports_are_distinct_bindable_and_below_the_ephemeral_range():
    low = _ephemeral_low()
    ports = [free_port() for _ in range(100)]
    assert len(set(ports)) == len(ports)
    assert all(1024 <= p < low for p in ports)
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", ports[-1]))


def test_a_taken_port_is_not_offered(monkeypatch):
    import bridge.session as session

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        taken = held.getsockname()[1]
        picks = iter([taken, taken, taken + 1 if taken + 1 < 65536 else taken - 1])

        class Fixed:
            def randrange(self, lo, hi):
                return next(picks)

        monkeypatch.setattr(session.random, "SystemRandom", Fixed)
        session._recent_ports.clear()
        assert free_port() != taken
