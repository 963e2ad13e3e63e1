"""Objects on the table: the scene file format, its validation, and the live scene the body renders.

Scene file (JSON, UTF-8)::

    {
      "description": "optional free text",
      "objects": [
        {"name": "red_ball", "colour": "red", "shape": "sphere", "size": 0.05, "position": [0.55, 0.15]},
        {"name": "can", "colour": [30, 60, 220], "shape": "cylinder", "size": [0.05, 0.08], "position": [0.7, -0.1]},
        {"name": "brick", "colour": "yellow", "shape": "box", "size": [0.06, 0.04, 0.03], "position": [0.5, 0.0],
         "yaw": 30}
      ]
    }

- ``name``: unique non-empty string.
- ``colour``: one of :data:`NAMED_COLOURS` or ``[r, g, b]`` integers 0..255. Colours close in hue to the hand's
  (magenta) are refused: the hand must be the only thing of its colour, because the brain finds it by colour.
- ``shape``: ``sphere`` (size = diameter), ``cylinder`` (size = [diameter, height], or one number for both; the axis
  is vertical) or ``box`` (size = [sx, sy, sz], or one number for a cube). Sizes in metres, each in [0.01, 0.30].
- ``position``: [x, y] of the object's centre on the table, base_link [m]; the object's footprint must lie on the
  table. Objects stand on the table top (z = 0).
- ``yaw`` (optional, boxes): rotation about the vertical [deg], default 0.
- Objects may touch but not intersect (``body.overlap``: each object's solid and its stand).
- ``stand`` (optional): height [m] of a thin grey post the object sits on, in [0, 0.30], default 0 (on the table
  top). Grey has no colour strength, so the brain sees only the object, raised to the stand's height: the gaze ->
  hand map is learned where the gaze meets the hand, and an object seen at that height is reached without parallax.
  ``lookreach sequence`` puts coloured objects lying on the table top on such a stand unless ``--stands as-given``.

Any other key, a missing key, a wrong type or value raises :class:`SceneError` (a ValueError) whose message starts with
the field's path, e.g. ``objects[2].position: ...``.
"""

from __future__ import annotations

import colorsys
import dataclasses
import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from body import model as M
from lookreach import jsondoc

SCENES_DIR = Path(__file__).resolve().parent / "scenes"

#: Saturated colours spread over the hue circle, away from the hand's magenta; plus low-saturation distractors.
NAMED_COLOURS: dict[str, tuple[int, int, int]] = {
    "red": (220, 30, 30),
    "orange": (240, 130, 20),
    "yellow": (230, 210, 20),
    "green": (30, 170, 50),
    "cyan": (20, 185, 200),
    "blue": (30, 60, 220),
    "white": (240, 240, 240),
    "black": (25, 25, 25),
    "grey": (128, 128, 128),
}
SHAPES = ("sphere", "cylinder", "box")
SIZE_RANGE = (0.01, 0.30)
#: Saturated colours whose hue is closer than this to the hand's are refused [deg].
HAND_HUE_EXCLUSION_DEG = 40.0
_OBJECT_KEYS = {"name", "colour", "shape", "size", "position", "yaw", "stand"}
#: The longest object name [characters].
MAX_NAME = 64
#: The most objects on the table. Every placement is checked against every object already there, and the camera
#: draws each one every period: 1600 small balls took 10 s to load and 7.7 ms a frame (three take 0.6 ms). The
#: brain tells objects apart by hue (16 bins), so a scene for it holds far fewer.
MAX_OBJECTS = 100
#: A stand is a grey cylinder of this diameter [m].
STAND_DIAMETER = 0.012
STAND_RANGE = (0.0, 0.30)
STAND_RGB = NAMED_COLOURS["grey"]
_FILE_KEYS = {"description", "objects"}


class SceneError(ValueError):
    """A scene (file or edit) that breaks the format; the message starts with the offending field's path."""


def hand_rgb() -> tuple[int, int, int]:
    """The hand's colour, from the URDF."""
    for v in M.urdf_visuals():
        if v.link == "sdh_hand":
            return v.rgb
    raise ValueError("the URDF has no visual on link 'sdh_hand'")


def hsv(rgb) -> tuple[float, float, float]:
    """Hue [deg], saturation and value [0, 1] of an RGB colour (0..255 each)."""
    h, s, v = colorsys.rgb_to_hsv(*(c / 255.0 for c in rgb))
    return 360.0 * h, s, v


def hue_distance(a: float, b: float) -> float:
    """The shorter way round the hue circle between two hues [deg]."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _parse_colour(value, where: str) -> tuple[int, int, int]:
    if isinstance(value, str):
        if value.lower() not in NAMED_COLOURS:
            raise SceneError(
                f"{where}: unknown colour {jsondoc.shorten(value)} (known: {', '.join(NAMED_COLOURS)} or [r, g, b])"
            )
        return NAMED_COLOURS[value.lower()]
    if (
        not isinstance(value, list | tuple)
        or len(value) != 3
        or not all(isinstance(c, int) and not isinstance(c, bool) for c in value)
    ):
        raise SceneError(f"{where}: expected a colour name or [r, g, b] integers, got {jsondoc.shorten(value)}")
    if not all(0 <= c <= 255 for c in value):
        raise SceneError(f"{where}: components must be in 0..255, got {list(value)}")
    rgb = (int(value[0]), int(value[1]), int(value[2]))
    hue, sat, _ = hsv(rgb)
    hand_hue, _, _ = hsv(hand_rgb())
    if sat > 0.3 and hue_distance(hue, hand_hue) < HAND_HUE_EXCLUSION_DEG:
        raise SceneError(
            f"{where}: {list(rgb)} is within {HAND_HUE_EXCLUSION_DEG:g} deg of hue of the hand's colour "
            f"{list(hand_rgb())}; the hand must be the only thing of its colour"
        )
    return rgb


def _number(value, where: str) -> float:
    if not jsondoc.is_finite_number(value):
        raise SceneError(f"{where}: expected a finite number, got {jsondoc.shorten(value)}")
    return float(value)


def _parse_size(shape: str, value, where: str) -> tuple[float, ...]:
    n = {"sphere": 1, "cylinder": 2, "box": 3}[shape]
    if isinstance(value, list | tuple):
        if len(value) not in (1, n):
            takes = "1 number (its diameter)" if n == 1 else f"1 or {n} numbers"
            raise SceneError(f"{where}: a {shape} takes {takes}, got {len(value)}")
        dims = [_number(v, f"{where}[{i}]") for i, v in enumerate(value)]
    else:
        dims = [_number(value, where)]
    if len(dims) == 1:
        dims = dims * n
    lo, hi = SIZE_RANGE
    for i, d in enumerate(dims):
        if not lo <= d <= hi:
            raise SceneError(f"{where}: {d} m is outside [{lo}, {hi}] m" + (f" (entry {i})" if n > 1 else ""))
    return tuple(dims)


def footprint_radius(shape: str, size: tuple[float, ...]) -> float:
    """Radius of the object's footprint on the table (its circumscribed circle) [m]."""
    if shape == "box":
        return 0.5 * math.hypot(size[0], size[1])
    return 0.5 * size[0]


def _metres(v: float) -> str:
    """A position for a message: millimetres as written, a huge one (1e308, 309 digits in fixed point) short."""
    return f"{v:.3f}" if abs(v) < 1e6 else f"{v:.3g}"


def _check_on_table(shape: str, size, x: float, y: float, where: str) -> None:
    table = M.table_extent()
    r = footprint_radius(shape, size)
    if not table.contains(x, y, margin=r):
        raise SceneError(
            f"{where}: ({_metres(x)}, {_metres(y)}) puts the object (footprint radius {r:.3f} m) off the table "
            f"x in [{table.x_min:.2f}, {table.x_max:.2f}], y in [{table.y_min:.2f}, {table.y_max:.2f}] m"
        )


@dataclass(frozen=True)
class SceneObject:
    """A static object standing on the table. ``colour`` may be a name or (r, g, b); it is stored as (r, g, b).
    ``size``: see the module docstring (a number is expanded per shape). ``position``: (x, y) on the table [m]."""

    name: str
    colour: tuple[int, int, int] | str
    shape: str
    size: tuple[float, ...] | float
    position: tuple[float, float]
    yaw: float = 0.0  # [deg], about the vertical
    stand: float = 0.0  # height of the grey post it sits on [m]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise SceneError(f"name: expected a non-empty string, got {jsondoc.shorten(self.name)}")
        if len(self.name) > MAX_NAME:  # names travel in every scene/list reply and report
            raise SceneError(f"name: at most {MAX_NAME} characters, got {len(self.name)}")
        if not self.name.isprintable():  # a newline or a direction override would garble every log line and report
            raise SceneError(f"name: only printable characters, got {jsondoc.shorten(self.name)}")
        object.__setattr__(
            self,
            "colour",
            _parse_colour(list(self.colour) if isinstance(self.colour, tuple) else self.colour, "colour"),
        )
        if self.shape not in SHAPES:
            raise SceneError(f"shape: unknown shape {jsondoc.shorten(self.shape)} (known: {', '.join(SHAPES)})")
        object.__setattr__(self, "size", _parse_size(self.shape, self.size, "size"))
        pos = self.position
        if not isinstance(pos, list | tuple) or len(pos) != 2:
            raise SceneError(f"position: expected [x, y], got {jsondoc.shorten(pos)}")
        x, y = _number(pos[0], "position[0]"), _number(pos[1], "position[1]")
        _check_on_table(self.shape, self.size, x, y, "position")
        object.__setattr__(self, "position", (x, y))
        object.__setattr__(self, "yaw", _number(self.yaw, "yaw"))
        stand = _number(self.stand, "stand")
        if not STAND_RANGE[0] <= stand <= STAND_RANGE[1]:
            raise SceneError(f"stand: {stand} m is outside [{STAND_RANGE[0]}, {STAND_RANGE[1]}] m")
        object.__setattr__(self, "stand", stand)

    @property
    def own_height(self) -> float:
        """The object's own height, without its stand [m]."""
        return self.size[0] if self.shape == "sphere" else self.size[-1] if self.shape == "cylinder" else self.size[2]

    @property
    def height(self) -> float:
        """Height of the object's top above the table [m]."""
        return self.stand + self.own_height

    @property
    def centre(self) -> tuple[float, float, float]:
        """The object's centre in base_link (on the table top or on its stand) [m]."""
        return (self.position[0], self.position[1], self.stand + 0.5 * self.own_height)

    def to_dict(self) -> dict:
        name = next((k for k, v in NAMED_COLOURS.items() if v == self.colour), None)
        out = {
            "name": self.name,
            "colour": name or list(self.colour),
            "shape": self.shape,
            "size": self.size[0] if len(set(self.size)) == 1 else list(self.size),
            "position": [self.position[0], self.position[1]],
        }
        if self.yaw:
            out["yaw"] = self.yaw
        if self.stand:
            out["stand"] = self.stand
        return out


def object_from_dict(d, where: str) -> SceneObject:
    """One object of a scene file; every error names ``where`` + the field."""
    if not isinstance(d, dict):
        raise SceneError(f"{where}: expected an object {{...}}, got {type(d).__name__}")
    unknown = set(d) - _OBJECT_KEYS
    if unknown:
        raise SceneError(f"{where}.{sorted(unknown)[0]}: unknown field (known: {', '.join(sorted(_OBJECT_KEYS))})")
    for key in ("name", "colour", "shape", "size", "position"):
        if key not in d:
            raise SceneError(f"{where}.{key}: missing")
    if not isinstance(d["shape"], str):
        raise SceneError(f"{where}.shape: expected a string, got {jsondoc.shorten(d['shape'])}")
    try:
        return SceneObject(
            name=d["name"],
            colour=d["colour"],
            shape=d["shape"],
            size=d["size"],
            position=d["position"],
            yaw=d.get("yaw", 0.0),
            stand=d.get("stand", 0.0),
        )
    except SceneError as err:
        raise SceneError(f"{where}.{err}") from None


@dataclass
class Scene:
    """The live set of objects on the table. Edits are validated like a scene file; ``version`` counts them."""

    description: str = ""
    _objects: dict[str, SceneObject] = field(default_factory=dict)
    version: int = 0

    @classmethod
    def of(cls, objects: Iterable[SceneObject], description: str = "") -> Scene:
        scene = cls(description=description)
        for obj in objects:
            scene.add(obj)
        return scene

    @property
    def objects(self) -> tuple[SceneObject, ...]:
        return tuple(self._objects.values())

    def __len__(self) -> int:
        return len(self._objects)

    def __contains__(self, name: str) -> bool:
        return name in self._objects

    def get(self, name: str) -> SceneObject:
        if name not in self._objects:
            raise SceneError(f"name: no object {jsondoc.shorten(name)} in the scene")
        return self._objects[name]

    def add(self, obj: SceneObject, where: str = "position") -> str:
        """Place an object; returns its name (which must be new). ``where`` names the object in an error."""
        if not isinstance(obj, SceneObject):
            raise SceneError(f"object: expected a SceneObject, got {type(obj).__name__}")
        if obj.name in self._objects:
            raise SceneError(f"name: {jsondoc.shorten(obj.name)} is already in the scene")
        if len(self._objects) >= MAX_OBJECTS:
            raise SceneError(f"objects: the table holds at most {MAX_OBJECTS} objects; remove one first")
        self._check_clear(obj, where)
        self._objects[obj.name] = obj
        self.version += 1
        return obj.name

    def move(self, name: str, x: float, y: float) -> SceneObject:
        """Move an object to (x, y) on the table."""
        old = self.get(name)
        new = dataclasses.replace(old, position=(x, y))  # everything else kept, its stand included
        self._check_clear(new, "position")
        self._objects[name] = new
        self.version += 1
        return new

    def _check_clear(self, obj: SceneObject, where: str) -> None:
        """SceneError if ``obj`` would intersect an object already on the table (body.overlap; touching is fine)."""
        from body.overlap import first_overlap  # body.overlap imports this module

        hit = first_overlap(obj, self._objects.values())
        if hit is not None:
            other, depth = hit
            raise SceneError(
                f"{where}: {jsondoc.shorten(obj.name)} at ({obj.position[0]:.3f}, {obj.position[1]:.3f}) would reach "
                f"{100 * depth:.1f} cm into {jsondoc.shorten(other.name)} at ({other.position[0]:.3f}, "
                f"{other.position[1]:.3f}); objects may touch, not intersect"
            )

    def remove(self, name: str) -> SceneObject:
        obj = self.get(name)
        del self._objects[name]
        self.version += 1
        return obj

    def clear(self) -> None:
        self._objects.clear()
        self.version += 1

    def to_dict(self) -> dict:
        out: dict = {"objects": [o.to_dict() for o in self._objects.values()]}
        if self.description:
            out = {"description": self.description, **out}
        return out

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=2) + "\n")


def scene_from_dict(data, source: str = "scene") -> Scene:
    if not isinstance(data, dict):
        raise SceneError(f"{source}: expected a JSON object with 'objects', got {type(data).__name__}")
    unknown = set(data) - _FILE_KEYS
    if unknown:
        raise SceneError(f"{sorted(unknown)[0]}: unknown field (known: {', '.join(sorted(_FILE_KEYS))})")
    if "objects" not in data:
        raise SceneError("objects: missing")
    objs = data["objects"]
    if not isinstance(objs, list):
        raise SceneError(f"objects: expected a list, got {type(objs).__name__}")
    if len(objs) > MAX_OBJECTS:
        raise SceneError(f"objects: {len(objs)} objects; a scene holds at most {MAX_OBJECTS}")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise SceneError(f"description: expected a string, got {jsondoc.shorten(desc)}")
    scene = Scene(description=desc)
    for i, d in enumerate(objs):
        obj = object_from_dict(d, f"objects[{i}]")
        if obj.name in scene:
            raise SceneError(f"objects[{i}].name: {jsondoc.shorten(obj.name)} is used twice")
        scene.add(obj, f"objects[{i}].position")
    return scene


def shipped_scenes() -> list[str]:
    return sorted(p.stem for p in SCENES_DIR.glob("*.json"))


def scene_path(name_or_path: str | Path) -> Path:
    """The file a scene comes from: a shipped scene's by name (``"three"``: a bare word without a suffix), else the
    path itself. Raises :class:`SceneError` for an unknown shipped name."""
    text = str(name_or_path)
    path = Path(text)
    if not path.suffix and path.name == text:
        shipped = SCENES_DIR / f"{text}.json"
        if not shipped.exists():
            raise SceneError(
                f"scene: no shipped scene {jsondoc.shorten(text)} (shipped: {', '.join(shipped_scenes())})"
            )
        return shipped
    return path


def load_scene(name_or_path: str | Path) -> Scene:
    """A shipped scene by name (``"three"``) or a scene file by path. Raises :class:`SceneError` on a bad file."""
    path = scene_path(name_or_path)
    try:
        text = jsondoc.read_text(path)
    except FileNotFoundError:
        raise SceneError(f"scene: no such file {path}") from None
    except UnicodeDecodeError as err:
        raise SceneError(f"scene: {path} is not UTF-8 text: {err}") from None
    except ValueError as err:  # too large to be a scene
        raise SceneError(f"scene: {err}") from None
    except OSError as err:  # a folder, no permission, ...
        raise SceneError(f"scene: cannot read {path}: {err.strerror or err}") from None
    try:
        data = jsondoc.parse(text)
    except ValueError as err:  # malformed JSON, or nested too deeply
        raise SceneError(f"scene: {path} is not valid JSON: {err}") from None
    return scene_from_dict(data, str(path))
