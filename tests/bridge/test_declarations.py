"""The order in which the nodes declare what a client asks for: the status queryable comes last, so a client that got
a status answer (a rig checks both nodes that way before anything else) finds every other declaration of that node."""

from __future__ import annotations

from unittest import mock

import pytest

from bridge import keys
from bridge.body_node import BodyNode, BodyNodeConfig
from bridge.brain_node import BrainNode, BrainNodeConfig
from bridge.session import SessionConfig


def _declared_in_order(node) -> list[str]:
    """Run the node's declarations against recording stand-ins for the session's entities."""
    order: list[str] = []

    def record(kind):
        def fn(what, *args, **kwargs):
            order.append(f"{kind}:{getattr(what, 'suffix', what)}")
            return mock.MagicMock()

        return fn

    for kind in ("publisher", "subscribe", "serve", "listen", "guard"):
        setattr(node, kind, record(kind))
    node._declare()
    return order


@pytest.mark.parametrize(
    "make, status",
    [
        (lambda: BodyNode(mock.MagicMock(), BodyNodeConfig(), SessionConfig()), keys.CONTROL_BODY_STATUS),
        (lambda: BrainNode(mock.MagicMock(), BrainNodeConfig(), SessionConfig()), keys.CONTROL_BRAIN_STATUS),
    ],
)
def test_the_status_queryable_is_declared_last(make, status):
    order = _declared_in_order(make())
    assert order[-1] == f"serve:{status}", order
    assert sum(entry.startswith("serve:") for entry in order) >= 3  # the other control queryables came before it
