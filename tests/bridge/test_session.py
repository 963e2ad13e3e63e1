"""The session configuration the nodes join the bus with."""

from __future__ import annotations

import json

import pytest

from bridge.session import SessionConfig


def test_every_data_lane_queues_a_whole_camera_frame():
    # A 320 x 240 rgb8 frame is four 64 kB batches: with Zenoh's default of two per lane its put waited for the
    # sending thread fragment by fragment (the body's image put 269 us against 35 us with room for it).
    sizes = json.loads(SessionConfig().zenoh_config().get_json("transport/link/tx/queue/size"))
    frame_batches = -(-(320 * 240 * 3) // 65535)
    for lane in ("real_time", "interactive_high", "data_high", "data"):
        assert sizes[lane] >= frame_batches, (lane, sizes)
    assert sizes["control"] == 2
    assert (
        json.loads(SessionConfig(tx_queue_batches=3).zenoh_config().get_json("transport/link/tx/queue/size"))[
            "interactive_high"
        ]
        == 3
    )


@pytest.mark.parametrize("bad", [0, 17, True])
def test_a_queue_size_out_of_range_is_refused(bad):
    with pytest.raises(ValueError, match="tx_queue_batches"):
        SessionConfig(tx_queue_batches=bad)
