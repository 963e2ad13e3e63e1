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


ROBOT_TOPICS = (keys.IMAGE, keys.CAMERA_INFO, keys.JOINT_STATES, keys.HAND_POSE, keys.HEAD_COMMAND, keys.HAND_TWIST)


@pytest.mark.parametrize(
    "role, make, controls",
    [
        ("body", lambda: BodyNode(mock.MagicMock(), BodyNodeConfig(), SessionConfig()), keys.BODY_CONTROLS),
        ("brain", lambda: BrainNode(mock.MagicMock(), BrainNodeConfig(), SessionConfig()), keys.BRAIN_CONTROLS),
    ],
)
def test_each_node_declares_the_keys_of_its_side_of_the_table(role, make, controls):
    """The key table (bridge.keys) is the contract: a node publishes the topics its side sends, subscribes to the
    robot topics the other side sends, and serves its control queryables, no more and no fewer."""
    order = _declared_in_order(make())
    published = {e.split(":", 1)[1] for e in order if e.startswith("publisher:")}
    subscribed = {e.split(":", 1)[1] for e in order if e.startswith("subscribe:")}
    served = {e.split(":", 1)[1] for e in order if e.startswith("serve:")}
    own = {t.suffix for t in keys.TOPICS if t.sender == role} - {keys.DIAGNOSTICS.suffix}  # diagnostics: Node's own
    assert published == own
    assert subscribed == {t.suffix for t in ROBOT_TOPICS if t.sender != role}
    assert served == set(controls)


def test_bridge_readme_documents_every_key_with_its_type_and_sender():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "bridge" / "README.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        m = re.fullmatch(r"`<ns>/([^`]+)`", cells[0]) if line.startswith("| `<ns>/") else None
        if m:
            rows[m.group(1)] = cells
    for topic in keys.TOPICS:
        assert topic.suffix in rows, topic.suffix
        cells = rows[topic.suffix]
        assert f"`{topic.msgtype}`" in cells[1], (topic.suffix, cells[1])
        assert cells[2].split("->")[0].strip().startswith(topic.sender if topic.sender != "any" else "body, brain")
    for control in keys.BODY_CONTROLS + keys.BRAIN_CONTROLS:
        assert control in rows, control
        assert rows[control][1] == ("body" if control in keys.BODY_CONTROLS else "brain")
