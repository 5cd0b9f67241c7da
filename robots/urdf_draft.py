"""A draft robot description from a bare URDF: ``waiter robot import my_robot.urdf --tray-link LINK``.

What the URDF's tree says is filled in; what it cannot say is marked ``TODO`` for the user:

- the **arm**: the moving joints on the path from the root link to ``tray_link``;
- the **legs**: the chains from the root to a leaf link with exactly three moving joints of their
  own (no arm joint); the foot frame is the chain's leaf link (the deepest with a collision sphere
  when several leaves share the joints), its geom the one the import names after that link; the
  four are ordered front-left, front-right, back-left, back-right by the hips' positions in the
  root link's frame at the zero posture (+x front, +y left);
- every other moving joint (a gripper's) is **locked** at 0 on import;
- **TODO**: the legs' standing posture (zeros: straight legs), the arm's start guess (zeros), the
  object's start position; ``waiter robot check`` then says what is still wrong.
"""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .urdf_import import MOVING, ImportError_, _transform

LEG_NAMES = ("fl", "fr", "bl", "br")


def _tree(urdf: Path):
    try:
        root = ET.parse(str(urdf)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ImportError_(f"{urdf}: not a readable URDF ({exc})") from None
    links = {el.get("name"): el for el in root.findall("link")}
    parent_joint = {j.find("child").get("link"): j for j in root.findall("joint")}
    children: dict[str, list[str]] = {}
    for child, j in parent_joint.items():
        children.setdefault(j.find("parent").get("link"), []).append(child)
    roots = [n for n in links if n not in parent_joint]
    if len(roots) != 1:
        raise ImportError_(f"{urdf}: expected one root link, found {roots}")
    return root.get("name") or urdf.stem, links, parent_joint, children, roots[0]


def _path(link: str, parent_joint: dict) -> list[ET.Element]:
    """The joints from the root link down to ``link``."""
    out = []
    while link in parent_joint:
        j = parent_joint[link]
        out.append(j)
        link = j.find("parent").get("link")
    return out[::-1]


def _moving(joints: list[ET.Element]) -> list[str]:
    return [j.get("name") for j in joints if j.get("type") in MOVING]


def _has_sphere(link: ET.Element) -> bool:
    return any(c.find("geometry/sphere") is not None for c in link.findall("collision"))


def draft_description(urdf: str | Path, tray_link: str, out_dir: str | Path, source: str | None = None) -> tuple[str, str]:
    """(the robot's name, the TOML text of its draft description, to be written into ``out_dir``);
    ``source``: how the description names the URDF (default: its path relative to ``out_dir``)."""
    urdf = Path(urdf)
    name, links, parent_joint, children, root = _tree(urdf)
    name = re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_").lower() or "my_robot"
    if tray_link not in links:
        raise ImportError_(f"{urdf}: --tray-link {tray_link!r} is not a link of the URDF")
    arm = _moving(_path(tray_link, parent_joint))
    if len(arm) < 3:
        raise ImportError_(f"{urdf}: the path to --tray-link {tray_link!r} has {len(arm)} moving joints; an arm needs at least 3")
    legs: dict[tuple[str, ...], str] = {}
    for leaf in (n for n in links if n not in children):
        path = _path(leaf, parent_joint)
        joints = tuple(_moving(path))
        if len(joints) != 3 or set(joints) & set(arm):
            continue
        best = legs.get(joints)
        if best is None or (_has_sphere(links[leaf]) and not _has_sphere(links[best])):
            legs[joints] = leaf
    if len(legs) != 4:
        raise ImportError_(f"{urdf}: found {len(legs)} legs (chains of three moving joints to a leaf link), not four: "
                           f"{[list(j) for j in legs] or 'none'}")
    joint = {j.get("name"): j for j in parent_joint.values()}
    quadrant = {}
    for joints, leaf in legs.items():
        hip = _pose_at_zero(joint[joints[0]], parent_joint)[:3, 3]
        key = ("f" if hip[0] > 0 else "b") + ("l" if hip[1] > 0 else "r")
        if key in quadrant:
            raise ImportError_(f"{urdf}: two legs ({list(quadrant[key][0])}, {list(joints)}) have their hips on the same side "
                               "(+x front, +y left in the root link's frame): order the legs in the description by hand")
        quadrant[key] = (joints, leaf)
    leg_joints = {j for joints in legs for j in joints}
    lock = [n for n, j in joint.items() if j.get("type") in MOVING and n not in leg_joints and n not in arm]
    ik = [arm[1], arm[2], arm[4]] if len(arm) >= 5 else arm[:3]
    rel = source or os.path.relpath(urdf.resolve(), Path(out_dir).resolve())
    q = json.dumps  # a JSON string is a TOML basic string

    lines = [f"# A draft description of {urdf.name}, written by `waiter robot import`: fill in the TODOs, then run",
             f"# `waiter robot check {name}.toml`; after a change of [import], `waiter robot import {name}.toml` rewrites the MJCF.",
             f"name = {q(name)}", f"model = {q(name + '.xml')}",
             'license = "TODO: whose model, which licence"', 'root_joint = "root"', f"trunk = {q(root)}", ""]
    for leg in LEG_NAMES:
        joints, leaf = quadrant[leg]
        lines += ["[[legs]]", f"name = {q(leg)}", "joints = [" + ", ".join(q(j) for j in joints) + "]",
                  f"foot_frame = {q(leaf)}", f"foot_geom = {q(_foot_geom(leaf, links, parent_joint))}",
                  "standing = [0.0, 0.0, 0.0]   # TODO: the standing posture (rad); straight legs are a singular stance", ""]
    lines += ["[arm]", "joints = [" + ", ".join(q(j) for j in arm) + "]",
              "start = [" + ", ".join("0.0" for _ in arm) + "]   # TODO: a first guess of the start posture (rad)",
              "ik_joints = [" + ", ".join(q(j) for j in ik) + "]   # moved to put the object at start.object, tray level", "",
              "[start]", "object = [0.0, -0.7, 1.0]   # TODO: the object's CoM at the start (m); the course is laid from it",
              "base_xy = [0.0, 0.0]", "base_yaw = 0.0   # the course runs along -y: turn the base so that it walks that way", "",
              "[import]", f"urdf = {q(rel)}", f"tray_link = {q(tray_link)}", "tray_pos = [0.0, 0.0, 0.0]", "tray_rpy = [0.0, 0.0, 0.0]"]
    if lock:
        lines.append("lock = { " + ", ".join(f"{q(j)} = 0.0" for j in lock) + " }   # neither a leg's nor the arm's")
    return name, "\n".join(lines) + "\n"


def _pose_at_zero(joint: ET.Element, parent_joint: dict) -> np.ndarray:
    """The pose of ``joint``'s frame in the root link's frame with every joint at zero."""
    T = np.eye(4)
    for j in _path(joint.find("child").get("link"), parent_joint):
        T = T @ _transform(j.find("origin"))
    return T


def _foot_geom(leaf: str, links: dict, parent_joint: dict) -> str:
    """The geom the import names after the deepest link of the foot's chain with a collision sphere
    (the leaf's own name when none has one)."""
    link = leaf
    while True:
        if _has_sphere(links[link]):
            spheres = [k for k, c in enumerate(links[link].findall("collision")) if c.find("geometry/sphere") is not None]
            return link if spheres[0] == 0 else f"{link}_{spheres[0]}"
        if link not in parent_joint:
            return leaf
        link = parent_joint[link].find("parent").get("link")
