"""The bus contract: key expressions, ROS 2 message types and QoS of every topic (see bridge/README.md).

Keys follow the zenoh-bridge-ros2dds layout (key = ROS 2 topic name without the leading slash) so that a ROS 2 robot
behind that bridge plugs in by topic name. Everything lives under one namespace, ``caren`` by default.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

DEFAULT_NAMESPACE = "caren"

# Frames (REP 103/105 conventions): the arm base, and the camera's optical frame (z forward, x right, y down).
BASE_FRAME = "base_link"
CAMERA_FRAME = "camera_optical_frame"


class Lane(Enum):
    """QoS class of a topic; bridge/session.py turns it into Zenoh priority / express / congestion control."""

    COMMAND = "command"  # brain -> body velocity commands: real-time priority, express (never batched)
    STATE = "state"  # small proprioceptive messages: interactive-high priority, express
    IMAGE = "image"  # camera frames and their camera_info: data-high, dropped rather than queued (latest-only)
    INFO = "info"  # telemetry, diagnostics: low priority, dropped under congestion


@dataclass(frozen=True)
class Topic:
    """One row of the key table: the key suffix under ``<ns>/``, the ROS 2 type carried, and its QoS lane."""

    suffix: str
    msgtype: str
    lane: Lane
    sender: str  # "body", "brain" or "any"

    def key(self, ns: str) -> str:
        return f"{ns}/{self.suffix}" if ns else self.suffix


IMAGE = Topic("camera/image_raw", "sensor_msgs/msg/Image", Lane.IMAGE, "body")
CAMERA_INFO = Topic("camera/camera_info", "sensor_msgs/msg/CameraInfo", Lane.IMAGE, "body")
JOINT_STATES = Topic("joint_states", "sensor_msgs/msg/JointState", Lane.STATE, "body")
HAND_POSE = Topic("hand/pose", "geometry_msgs/msg/PoseStamped", Lane.STATE, "body")
CLOCK = Topic("clock", "rosgraph_msgs/msg/Clock", Lane.STATE, "body")
HEAD_COMMAND = Topic("head_controller/commands", "std_msgs/msg/Float64MultiArray", Lane.COMMAND, "brain")
HAND_TWIST = Topic("servo_node/delta_twist_cmds", "geometry_msgs/msg/TwistStamped", Lane.COMMAND, "brain")
# Telemetry: a std_msgs/String holding one JSON document, so `ros2 topic echo` shows it too (bridge/README.md).
TELEMETRY = Topic("brain/telemetry", "std_msgs/msg/String", Lane.INFO, "brain")
DIAGNOSTICS = Topic("diagnostics", "diagnostic_msgs/msg/DiagnosticArray", Lane.INFO, "any")

TOPICS: tuple[Topic, ...] = (
    IMAGE,
    CAMERA_INFO,
    JOINT_STATES,
    HAND_POSE,
    CLOCK,
    HEAD_COMMAND,
    HAND_TWIST,
    TELEMETRY,
    DIAGNOSTICS,
)

# Liveliness tokens: one per process, so each side notices the other appearing and disappearing.
ALIVE_BODY = "alive/body"
ALIVE_BRAIN = "alive/brain"

# Experiment control: Zenoh queryables, JSON request in the query payload, JSON reply (formats: bridge/control.py).
CONTROL_SCENE_LIST = "control/scene/list"
CONTROL_SCENE_ADD = "control/scene/add"
CONTROL_SCENE_MOVE = "control/scene/move"
CONTROL_SCENE_REMOVE = "control/scene/remove"
CONTROL_BODY_STATUS = "control/body/status"
CONTROL_BODY_RESET = "control/body/reset"  # simulation only: arm, hand and head back to the initial posture
CONTROL_BODY_RUN = "control/body/run"  # gated lockstep: how many periods the body may run (reproducible experiments)
CONTROL_BRAIN_MODE = "control/brain/mode"
CONTROL_BRAIN_SAVE = "control/brain/maps/save"
CONTROL_BRAIN_LOAD = "control/brain/maps/load"
CONTROL_BRAIN_STATUS = "control/brain/status"
CONTROL_BRAIN_OBSTACLES = "control/brain/obstacles"
CONTROL_BRAIN_RESET = "control/brain/reset"  # the controller's fields back to rest (learned maps and mode kept)

BODY_CONTROLS = (
    CONTROL_SCENE_LIST,
    CONTROL_SCENE_ADD,
    CONTROL_SCENE_MOVE,
    CONTROL_SCENE_REMOVE,
    CONTROL_BODY_STATUS,
    CONTROL_BODY_RESET,
    CONTROL_BODY_RUN,
)
BRAIN_CONTROLS = (
    CONTROL_BRAIN_MODE,
    CONTROL_BRAIN_SAVE,
    CONTROL_BRAIN_LOAD,
    CONTROL_BRAIN_STATUS,
    CONTROL_BRAIN_OBSTACLES,
    CONTROL_BRAIN_RESET,
)


def check_namespace(ns: str) -> str:
    """A namespace must be a plain key prefix: non-empty chunks, no wildcards or Zenoh special characters."""
    if not ns:
        raise ValueError("namespace must not be empty")
    bad = set("*$?#[]{} ") & set(ns)
    if bad or ns.startswith("/") or ns.endswith("/") or "//" in ns:
        raise ValueError(f"invalid namespace {ns!r}: use chunks like 'caren' or 'lab/robot1' without wildcards")
    return ns


@dataclass(frozen=True)
class Keys:
    """All key expressions of one robot (namespace ``ns``)."""

    ns: str = DEFAULT_NAMESPACE

    def __post_init__(self) -> None:
        check_namespace(self.ns)

    def of(self, topic: Topic) -> str:
        return topic.key(self.ns)

    def sub(self, suffix: str) -> str:
        return f"{self.ns}/{suffix}"

    @property
    def image(self) -> str:
        return self.of(IMAGE)

    @property
    def camera_info(self) -> str:
        return self.of(CAMERA_INFO)

    @property
    def joint_states(self) -> str:
        return self.of(JOINT_STATES)

    @property
    def hand_pose(self) -> str:
        return self.of(HAND_POSE)

    @property
    def clock(self) -> str:
        return self.of(CLOCK)

    @property
    def head_command(self) -> str:
        return self.of(HEAD_COMMAND)

    @property
    def hand_twist(self) -> str:
        return self.of(HAND_TWIST)

    @property
    def telemetry(self) -> str:
        return self.of(TELEMETRY)

    @property
    def diagnostics(self) -> str:
        return self.of(DIAGNOSTICS)

    @property
    def alive_body(self) -> str:
        return self.sub(ALIVE_BODY)

    @property
    def alive_brain(self) -> str:
        return self.sub(ALIVE_BRAIN)
