"""Robot descriptions: one small TOML file per robot, beside its model, that names everything the
controller, the planners and the scenes take from a particular robot.

A description says which MJCF file is the model (the single source for MuJoCo and Pinocchio; a
URDF is converted by :mod:`robots.urdf_import`), which joint is the free joint and which body the
trunk, the four legs in a declared order (front-left, front-right, back-left, back-right of the
model's own front: the trot swings the diagonals 1st + 4th and 2nd + 3rd) with their joints, foot
frames and foot geoms, the arm's joints, the tray (the paper's tray where the robot has none), the
standing posture, where the object starts and the robot stands, and the gain-scaling rule. Nothing
outside ``robots/`` names a joint, a leg or a frame of a robot: it reads them from here.

File format (every key, with the defaults, in ``docs`` and in the shipped ``robots/models/*.toml``)::

    name = "my_robot"
    model = "my_robot.xml"             # MJCF, relative to this file
    license = "whose model, which license"
    root_joint = "root"                # the free joint
    trunk = "trunk"                    # the body that perturbation pushes act on
    [[legs]]                           # exactly four
    name = "fl"; joints = ["..", "..", ".."]; foot_frame = ".."; foot_geom = ".."; standing = [0, 0.8, -1.5]
    [arm]
    joints = [...]; start = [...]; ik_joints = [three of them]
    [tray]                             # the names the model gives the tray (the importer writes these)
    body = "tray"; geom = "tray"; site = "tray_top"
    [start]
    object = [0.0, -0.7, 0.8]; base_xy = [0.0, 0.0]; base_yaw = 0.0
    [import]                           # optional: the MJCF is made from this URDF (waiter robot import)
    urdf = "my_robot.urdf"; tray_link = ".."; tray_pos = [0, 0, 0]; tray_rpy = [0, 0, 0]
    lock = {gripper = 0.0}; limits = {joint = {effort = 30.0, velocity = 3.0}}
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import UnknownNameError, WaiterError

MODEL_DIR = Path(__file__).resolve().parent / "models"
"""The shipped models and their descriptions (``<name>.toml`` beside ``<name>.xml``)."""
LEG_ROLES = ("front-left", "front-right", "back-left", "back-right")
"""What the four legs of a description are, in their declared order."""
TRAY_CLEARANCE_DIP = 0.15
"""How far below the object's start height the course's lintel is (m): the paper's 0.80 -> 0.65 m.
The rule that lays the course for any robot: :func:`robots.course.course_for`."""


class DescriptionError(WaiterError):
    """A robot description is missing a key, has a wrong value, or names what its model lacks."""


@dataclass(frozen=True)
class Leg:
    """One leg: its name (a short label), its three joints hip to foot, the Pinocchio frame of the
    foot's contact point (an MJCF site or body), the MuJoCo geom that touches the ground (a sphere),
    and its standing joint angles."""

    name: str
    joints: tuple[str, ...]
    foot_frame: str
    foot_geom: str
    standing: tuple[float, ...]


@dataclass(frozen=True)
class Arm:
    """The arm: its joints (base to tray), the start angles, and the three joints the start's inverse
    kinematics moves to put the object at its start position with the tray level."""

    joints: tuple[str, ...]
    start: tuple[float, ...]
    ik_joints: tuple[str, ...]


@dataclass(frozen=True)
class Tray:
    """Names of the tray in the model: its body, its collision box and the contact frame (a site on
    the top face's centre, z along the tray's normal)."""

    body: str = "tray"
    geom: str = "tray"
    site: str = "tray_top"


@dataclass(frozen=True)
class Start:
    """The start: the object's CoM ``object`` (m, {W}: the course is laid from it), the base's
    horizontal position ``base_xy`` and heading ``base_yaw`` (rad; the robot walks toward -y, so
    the arm's direction is turned onto -y)."""

    object: tuple[float, float, float] = (0.0, -0.7, 0.8)
    base_xy: tuple[float, float] = (0.0, 0.0)
    base_yaw: float = 0.0


@dataclass(frozen=True)
class RobotDescription:
    """Everything that is particular to one robot (see the module doc for the file format)."""

    name: str
    model: Path
    legs: tuple[Leg, ...]
    arm: Arm
    root_joint: str = "root"
    trunk: str = "trunk"
    tray: Tray = field(default_factory=Tray)
    start: Start = field(default_factory=Start)
    imports: dict = field(default_factory=dict)
    """The ``[import]`` table: how the model was made from a URDF (:func:`robots.urdf_import.import_description`)."""
    source: Path | None = None
    """The description file itself (None for one built in code)."""
    license: str = ""
    """Whose model this is and under which license (credited in robots/models/NOTICE.md)."""

    @property
    def leg_names(self) -> tuple[str, ...]:
        return tuple(leg.name for leg in self.legs)

    @property
    def leg_joints(self) -> tuple[str, ...]:
        return tuple(j for leg in self.legs for j in leg.joints)

    @property
    def foot_frames(self) -> tuple[str, ...]:
        return tuple(leg.foot_frame for leg in self.legs)

    @property
    def foot_geoms(self) -> tuple[str, ...]:
        return tuple(leg.foot_geom for leg in self.legs)

    @property
    def lintel_height(self) -> float:
        """The course's gap height for this robot: the object's start height less the paper's dip."""
        return self.start.object[2] - TRAY_CLEARANCE_DIP


def shipped_robots() -> dict[str, Path]:
    """The robots that ship with the package, by name: every ``robots/models/<name>.toml``."""
    return {p.stem: p for p in sorted(MODEL_DIR.glob("*.toml"))}


def find_description(name: str = "", path: str = "") -> RobotDescription:
    """The description of shipped robot ``name``, or the one in the file ``path`` (which wins)."""
    if path:
        return load_description(path)
    robots = shipped_robots()
    if name not in robots:
        raise UnknownNameError("robot.name", name, sorted(robots))
    return load_description(robots[name])


def load_description(path: str | Path) -> RobotDescription:
    """Read and check a description file; every problem names the file, the key and what is allowed."""
    p = Path(path)
    if not p.is_file():
        raise DescriptionError(f"robot description {str(p)!r} does not exist (expected a .toml file)")
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise DescriptionError(f"robot description {str(p)!r} is not valid TOML: {exc}") from None
    return parse_description(raw, p)


_TOP_KEYS = {"name", "model", "root_joint", "trunk", "legs", "arm", "tray", "start", "license", "import"}
_LEG_KEYS = {"name", "joints", "foot_frame", "foot_geom", "standing"}
_ARM_KEYS = {"joints", "start", "ik_joints"}
_START_KEYS = {"object", "base_xy", "base_yaw"}


def parse_description(raw: dict[str, Any], source: Path | None = None) -> RobotDescription:
    """A :class:`RobotDescription` from the parsed TOML ``raw`` (``source``: the file, for messages
    and for the model's relative path)."""
    where = str(source) if source is not None else "robot description"
    _known(raw, _TOP_KEYS, where, "")
    name = _string(raw, "name", where)
    model_rel = _string(raw, "model", where)
    base = source.parent if source is not None else MODEL_DIR
    model = (base / model_rel).resolve()
    if not model.is_file() and not raw.get("import"):
        raise DescriptionError(f"{where}: model = {model_rel!r}: no such file {str(model)!r} "
                               "(an MJCF file; convert a URDF with 'waiter robot import')")
    legs_raw = raw.get("legs")
    if not isinstance(legs_raw, list) or len(legs_raw) != 4:
        n = len(legs_raw) if isinstance(legs_raw, list) else 0
        raise DescriptionError(f"{where}: [[legs]] has {n} entries: expected exactly 4, in the order "
                               f"{', '.join(LEG_ROLES)}")
    legs = []
    for i, leg in enumerate(legs_raw):
        key = f"legs[{i}] ({LEG_ROLES[i]})"
        if not isinstance(leg, dict):
            raise DescriptionError(f"{where}: {key} must be a table")
        _known(leg, _LEG_KEYS, where, f"{key}.")
        joints = _names(leg, "joints", where, key, 3)
        legs.append(Leg(_string(leg, "name", where, key), joints, _string(leg, "foot_frame", where, key),
                        _string(leg, "foot_geom", where, key), _numbers(leg, "standing", where, key, 3)))
    dup = _duplicates([leg.name for leg in legs]) or _duplicates([j for leg in legs for j in leg.joints])
    if dup:
        raise DescriptionError(f"{where}: {dup!r} is named twice in [[legs]]: each leg and joint once")
    arm_raw = raw.get("arm")
    if not isinstance(arm_raw, dict):
        raise DescriptionError(f"{where}: missing [arm] (its joints, start angles and the three ik_joints)")
    _known(arm_raw, _ARM_KEYS, where, "arm.")
    joints = _names(arm_raw, "joints", where, "arm")
    start = _numbers(arm_raw, "start", where, "arm", len(joints))
    ik = _names(arm_raw, "ik_joints", where, "arm", 3)
    for j in ik:
        if j not in joints:
            raise DescriptionError(f"{where}: arm.ik_joints names {j!r}, which is not in arm.joints {list(joints)}")
    tray_raw = raw.get("tray", {})
    if not isinstance(tray_raw, dict):
        raise DescriptionError(f"{where}: [tray] must be a table")
    _known(tray_raw, {"body", "geom", "site"}, where, "tray.")
    tray = Tray(**{k: _string(tray_raw, k, where, "tray") for k in tray_raw})
    st_raw = raw.get("start", {})
    if not isinstance(st_raw, dict):
        raise DescriptionError(f"{where}: [start] must be a table")
    _known(st_raw, _START_KEYS, where, "start.")
    st = Start()
    st = Start(
        object=_numbers(st_raw, "object", where, "start", 3) if "object" in st_raw else st.object,
        base_xy=_numbers(st_raw, "base_xy", where, "start", 2) if "base_xy" in st_raw else st.base_xy,
        base_yaw=_number(st_raw, "base_yaw", where, "start") if "base_yaw" in st_raw else st.base_yaw,
    )
    if st.object[2] - TRAY_CLEARANCE_DIP <= 0.0:
        raise DescriptionError(f"{where}: start.object = {list(st.object)}: its height must exceed {TRAY_CLEARANCE_DIP} m "
                               "(the course's lintel stands that far below it)")
    return RobotDescription(
        name=name, model=model, legs=tuple(legs), arm=Arm(joints, start, ik),
        root_joint=_string(raw, "root_joint", where) if "root_joint" in raw else "root",
        trunk=_string(raw, "trunk", where) if "trunk" in raw else "trunk",
        tray=tray, start=st, imports=_table(raw, "import", where),
        source=source, license=_string(raw, "license", where) if "license" in raw else "",
    )


def _table(raw: dict, key: str, where: str) -> dict:
    v = raw.get(key, {})
    if not isinstance(v, dict):
        raise DescriptionError(f"{where}: [{key}] must be a table")
    return v


def _known(table: dict, allowed: set[str], where: str, prefix: str) -> None:
    for key in table:
        if key not in allowed:
            raise DescriptionError(f"{where}: unknown key {prefix}{key}; allowed: {', '.join(sorted(allowed))}")


def _string(table: dict, key: str, where: str, section: str = "") -> str:
    dotted = f"{section}.{key}" if section else key
    v = table.get(key)
    if not isinstance(v, str) or not v:
        raise DescriptionError(f"{where}: {dotted} = {v!r}: expected a non-empty string")
    return v


def _names(table: dict, key: str, where: str, section: str, n: int | None = None) -> tuple[str, ...]:
    v = table.get(key)
    if not isinstance(v, list) or not v or not all(isinstance(x, str) and x for x in v) or (n is not None and len(v) != n):
        size = f"{n} " if n is not None else ""
        raise DescriptionError(f"{where}: {section}.{key} = {v!r}: expected a list of {size}names")
    if len(set(v)) != len(v):
        raise DescriptionError(f"{where}: {section}.{key} = {v!r}: a name is repeated")
    return tuple(v)


def _number(table: dict, key: str, where: str, section: str) -> float:
    v = table.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise DescriptionError(f"{where}: {section}.{key} = {v!r}: expected a finite number")
    return float(v)


def _numbers(table: dict, key: str, where: str, section: str, n: int) -> tuple[float, ...]:
    v = table.get(key)
    if (not isinstance(v, list) or len(v) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)):
        raise DescriptionError(f"{where}: {section}.{key} = {v!r}: expected a list of {n} finite numbers")
    return tuple(float(x) for x in v)


def _duplicates(items: list[str]) -> str:
    seen: set[str] = set()
    for x in items:
        if x in seen:
            return x
        seen.add(x)
    return ""
