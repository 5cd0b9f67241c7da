"""URDF -> MJCF: one model file that MuJoCo and Pinocchio both read (``waiter robot import``).

The conversion, rule by rule:

- **Bodies**: one MJCF body per moving link (the root link, and each link below a revolute,
  continuous or prismatic joint); a link below a fixed joint (or a joint the description locks, at
  its lock value) is merged into the body it hangs from, and kept as a *site* of the same name at
  its frame, so every URDF frame stays a frame (Pinocchio reads MJCF sites as frames). The root
  body gets the free joint ``root``.
- **Inertia**: the merged links' masses, centres of mass and inertias added up about the body's
  CoM (parallel-axis rule), as Pinocchio's URDF parser merges fixed links; written diagonalised
  (``diaginertia`` + ``quat``) at full double precision. A link's inertia that is not positive
  definite (placeholder values of nearly massless links) is added as it is, as Pinocchio adds it; the
  body's sum must be positive definite.
- **Joints**: hinge or slide with the URDF axis, its position range (``continuous``: none), and its
  effort and velocity limits as a torque motor (``ctrlrange`` = +-effort) and the custom numeric
  ``velocity_limit:<joint>``; limits may be overridden per joint. URDF damping and friction are
  dropped (the controller's model has none, so the simulator has none either).
- **Collisions**: boxes, cylinders and spheres kept, each geom named after its link (``<link>``,
  then ``<link>_1``, ...); a mesh collision (which MuJoCo would need the file for, and which is
  not a contact shape the controller reasons about) is replaced by the link's inertia-equivalent
  box: the box of the link's mass whose inertia about the link's CoM equals the link's, at the CoM
  and along its principal axes. Visual elements are dropped. Robot geoms collide with the world,
  not with each other, and with a negligible friction so that the ground's value holds.
- **Tray**: the paper's tray (a 1 kg, 0.2 x 0.2 x 0.016 m box with its own inertia) fixed to a
  link at a given pose, with the contact frame ``tray_top`` on its top face (z along the normal).
"""

from __future__ import annotations

import math
import site
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import WaiterError

ROOT_JOINT = "root"
TRAY_SIZE = (0.2, 0.2, 0.016)
TRAY_MASS = 1.0
PACKAGE_PREFIX = "example-robot-data://"
"""A URDF named ``example-robot-data://<robot>/<path>`` is looked up in the example-robot-data package
(the ``robots`` extra)."""
MOVING = ("revolute", "continuous", "prismatic")


class ImportError_(WaiterError):
    """The URDF cannot be read or converted (named: which file, which element, what is wrong)."""


@dataclass
class ImportOptions:
    """What the URDF lacks and the MJCF needs: the model's name, the tray mount, joints to lock and
    per-joint limit overrides (``{joint: {"effort": N m, "velocity": rad/s}}``)."""

    name: str
    tray_link: str
    tray_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tray_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    lock: dict[str, float] = field(default_factory=dict)
    limits: dict[str, dict[str, float]] = field(default_factory=dict)
    header: str = ""
    """A comment written at the top of the MJCF (where the model comes from, its license)."""


_IMPORT_KEYS = {"urdf", "tray_link", "tray_pos", "tray_rpy", "lock", "limits", "header"}


def import_options(desc) -> tuple[Path, ImportOptions]:
    """The URDF file and the conversion options of a description's ``[import]`` table."""
    raw = desc.imports
    where = f"{desc.source or desc.name}: [import]"
    if not raw:
        raise ImportError_(f"{desc.source or desc.name}: no [import] table (urdf, tray_link, ...): the model is not made from a URDF")
    for k in raw:
        if k not in _IMPORT_KEYS:
            raise ImportError_(f"{where}: unknown key {k!r}; allowed: {', '.join(sorted(_IMPORT_KEYS))}")
    for k in ("urdf", "tray_link"):
        if not isinstance(raw.get(k), str) or not raw[k]:
            raise ImportError_(f"{where}: {k} = {raw.get(k)!r}: expected a non-empty string")

    def vec(k):
        v = raw.get(k, [0.0, 0.0, 0.0])
        if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise ImportError_(f"{where}: {k} = {v!r}: expected a list of 3 numbers")
        return tuple(float(x) for x in v)

    lock, limits = raw.get("lock", {}), raw.get("limits", {})
    if not isinstance(lock, dict) or not all(isinstance(v, (int, float)) for v in lock.values()):
        raise ImportError_(f"{where}: lock = {lock!r}: expected a table {{joint = angle}}")
    if not isinstance(limits, dict) or not all(isinstance(v, dict) and set(v) <= {"effort", "velocity"} for v in limits.values()):
        raise ImportError_(f"{where}: limits = {limits!r}: expected a table {{joint = {{effort = .., velocity = ..}}}}")
    base = desc.source.parent if desc.source is not None else None
    header = raw.get("header", "") or (f"{desc.name}: imported from {raw['urdf']} by legged-waiter's URDF import "
                                        f"(robots/urdf_import.py).\n{desc.license}")
    opts = ImportOptions(desc.name, raw["tray_link"], vec("tray_pos"), vec("tray_rpy"),
                         {k: float(v) for k, v in lock.items()}, {k: {a: float(b) for a, b in v.items()} for k, v in limits.items()},
                         header)
    return resolve_urdf(raw["urdf"], base), opts


def import_description(desc, out: Path | None = None) -> Path:
    """Write the MJCF of a description's ``[import]`` table to ``out`` (default: its ``model`` path)."""
    urdf, opts = import_options(desc)
    path = Path(out) if out is not None else desc.model
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(convert(urdf, opts), encoding="utf-8")
    return path


def resolve_urdf(path: str, base: Path | None = None) -> Path:
    """The URDF file of ``path``: a file path (relative to ``base``), or ``example-robot-data://...``."""
    if path.startswith(PACKAGE_PREFIX):
        rel = path[len(PACKAGE_PREFIX):]
        roots = [Path(p) for p in (*site.getsitepackages(), site.getusersitepackages(), *sys.path) if p]
        for r in roots:
            cand = r / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / rel
            if cand.is_file():
                return cand
        raise ImportError_(f"urdf = {path!r}: not found; install the example-robot-data package "
                           "(pip install 'legged-waiter[robots]')")
    p = Path(path)
    if not p.is_absolute() and base is not None:
        p = base / p
    if not p.is_file():
        raise ImportError_(f"urdf = {path!r}: no such file {str(p)!r}")
    return p


# -- small rigid-body helpers ---------------------------------------------------------------------
def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    vals = [float(x) for x in text.split()]
    if len(vals) != n:
        raise ImportError_(f"expected {n} numbers, got {text!r}")
    return np.array(vals)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's rpy: fixed-axis roll about x, then pitch about y, then yaw about z (R = Rz Ry Rx)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _transform(origin: ET.Element | None) -> np.ndarray:
    T = np.eye(4)
    if origin is not None:
        T[:3, :3] = rpy_matrix(_floats(origin.get("rpy"), 3))
        T[:3, 3] = _floats(origin.get("xyz"), 3)
    return T


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    return q / np.linalg.norm(q)


def _num(x: float) -> str:
    return repr(float(x)) if x != 0 else "0"


def _nums(xs) -> str:
    return " ".join(_num(x) for x in xs)


@dataclass
class _Inertia:
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    """About the CoM, in the body frame."""

    def add(self, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
        """Add a rigid body of ``mass`` at ``com`` with ``inertia`` about its CoM (all in this frame)."""
        if mass <= 0:
            return
        total = self.mass + mass
        c = (self.mass * self.com + mass * com) / total

        def shift(m, p):
            d = p - c
            return m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))

        self.inertia = self.inertia + shift(self.mass, self.com) + inertia + shift(mass, com)
        self.mass, self.com = total, c


def _box_from_inertia(mass: float, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The box of ``mass`` whose inertia about its centre equals ``inertia``: half sizes and axes."""
    w, V = np.linalg.eigh(0.5 * (inertia + inertia.T))
    s = 6.0 / mass * np.array([w[1] + w[2] - w[0], w[0] + w[2] - w[1], w[0] + w[1] - w[2]])
    half = 0.5 * np.sqrt(np.clip(s, 1e-6, None))
    if np.linalg.det(V) < 0:
        V[:, 0] *= -1
    return half, V


# -- the conversion -------------------------------------------------------------------------------
@dataclass
class _Link:
    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    collisions: list[tuple[np.ndarray, ET.Element]]


def _read_links(root: ET.Element) -> dict[str, _Link]:
    links = {}
    for el in root.findall("link"):
        name = el.get("name")
        mass, com, I = 0.0, np.zeros(3), np.zeros((3, 3))
        ine = el.find("inertial")
        if ine is not None:
            m_el = ine.find("mass")
            mass = float(m_el.get("value")) if m_el is not None else 0.0
            T = _transform(ine.find("origin"))
            i_el = ine.find("inertia")
            if i_el is not None:
                g = lambda k: float(i_el.get(k, 0.0))  # noqa: E731
                I = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]])
            com, I = T[:3, 3], T[:3, :3] @ I @ T[:3, :3].T
        cols = [(_transform(c.find("origin")), c.find("geometry")) for c in el.findall("collision")]
        links[name] = _Link(name, mass, com, I, [(T, g) for T, g in cols if g is not None and len(g)])
    return links


def convert(urdf_path: str | Path, opts: ImportOptions) -> str:
    """The MJCF text of the URDF at ``urdf_path`` with the tray and actuators of ``opts``."""
    try:
        root = ET.parse(str(urdf_path)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ImportError_(f"{urdf_path}: not a readable URDF ({exc})") from None
    links = _read_links(root)
    joints = {j.get("name"): j for j in root.findall("joint")}
    children: dict[str, list[ET.Element]] = {}
    child_links = set()
    for j in joints.values():
        children.setdefault(j.find("parent").get("link"), []).append(j)
        child_links.add(j.find("child").get("link"))
    roots = [n for n in links if n not in child_links]
    if len(roots) != 1:
        raise ImportError_(f"{urdf_path}: expected one root link, found {roots}")
    for name in list(opts.lock) + list(opts.limits):
        if name not in joints:
            raise ImportError_(f"{urdf_path}: joint {name!r} (locked or with a limit override) is not in the URDF; "
                               f"its joints: {', '.join(joints)}")
    if opts.tray_link not in links:
        raise ImportError_(f"{urdf_path}: tray link {opts.tray_link!r} is not in the URDF")

    # every link: its body (moving ancestor) and its pose in that body
    body_of: dict[str, str] = {roots[0]: roots[0]}
    pose: dict[str, np.ndarray] = {roots[0]: np.eye(4)}
    body_joint: dict[str, ET.Element | None] = {roots[0]: None}
    body_parent: dict[str, tuple[str, np.ndarray]] = {}
    order = [roots[0]]
    stack = [roots[0]]
    while stack:
        parent = stack.pop()
        for j in reversed(children.get(parent, [])):
            child = j.find("child").get("link")
            T = pose[parent] @ _transform(j.find("origin"))
            jtype = j.get("type")
            name = j.get("name")
            if jtype in MOVING and name not in opts.lock:
                body_of[child], pose[child], body_joint[child] = child, np.eye(4), j
                body_parent[child] = (body_of[parent], T)
                order.append(child)
            else:
                if name in opts.lock and jtype in MOVING:
                    R = _axis_angle(_floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, 3, 0.0)
                                    if j.find("axis") is not None else np.array([1.0, 0, 0]), opts.lock[name])
                    L = np.eye(4)
                    L[:3, :3] = R
                    T = T @ L
                body_of[child], pose[child] = body_of[parent], T
            stack.append(child)

    inertia = {b: _Inertia() for b in order}
    for name, link in links.items():
        T = pose[name]
        inertia[body_of[name]].add(link.mass, T[:3, :3] @ link.com + T[:3, 3], T[:3, :3] @ link.inertia @ T[:3, :3].T)
    tray_T = pose[opts.tray_link] @ np.block([[rpy_matrix(np.array(opts.tray_rpy)), np.array(opts.tray_pos)[:, None]],
                                              [np.zeros((1, 3)), np.ones((1, 1))]])
    tray_body = body_of[opts.tray_link]

    out = ['<mujoco model="%s">' % opts.name]
    if opts.header:
        out.insert(0, "<!--\n" + opts.header.rstrip() + "\n-->")
    out += ['  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>',
            '  <default>',
            '    <joint armature="0" damping="0"/>',
            '    <geom contype="2" conaffinity="1" condim="3" friction="0.001 0.005 0.0001" rgba="0.7 0.7 0.7 1"/>',
            '    <site group="3" rgba="1 0 0 1"/>',
            '  </default>',
            '  <worldbody>']
    actuated: list[tuple[str, float, float]] = []

    def write_body(b: str, depth: int) -> None:
        pad = "  " * depth
        if b == order[0]:
            out.append(f'{pad}<body name="{b}" pos="0 0 0">')
            out.append(f'{pad}  <freejoint name="{ROOT_JOINT}"/>')
        else:
            _, T = body_parent[b]
            out.append(f'{pad}<body name="{b}" pos="{_nums(T[:3, 3])}" quat="{_nums(matrix_to_quat(T[:3, :3]))}">')
        ib = inertia[b]
        if ib.mass > 0:
            w, V = np.linalg.eigh(0.5 * (ib.inertia + ib.inertia.T))
            if np.linalg.det(V) < 0:
                V[:, 0] *= -1
            out.append(f'{pad}  <inertial pos="{_nums(ib.com)}" quat="{_nums(matrix_to_quat(V))}" mass="{_num(ib.mass)}" '
                       f'diaginertia="{_nums(np.clip(w, 1e-12, None))}"/>')
        j = body_joint[b]
        if j is not None:
            name, jtype = j.get("name"), j.get("type")
            axis = _floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, 3, 0.0)
            if not np.any(axis):
                axis = np.array([1.0, 0.0, 0.0])
            lim = j.find("limit")
            attrs = f'name="{name}" type="{"slide" if jtype == "prismatic" else "hinge"}" axis="{_nums(axis)}"'
            if jtype != "continuous" and lim is not None and lim.get("lower") is not None:
                attrs += f' range="{_num(float(lim.get("lower")))} {_num(float(lim.get("upper")))}"'
            out.append(f"{pad}  <joint {attrs}/>")
            over = opts.limits.get(name, {})
            effort = over.get("effort", float(lim.get("effort", 0.0)) if lim is not None else 0.0)
            velocity = over.get("velocity", float(lim.get("velocity", 0.0)) if lim is not None else 0.0)
            if effort <= 0 or velocity <= 0:
                raise ImportError_(f"{urdf_path}: joint {name!r} has no effort or velocity limit; give one "
                                   "(limits.<joint> = {{effort = ..., velocity = ...}})")
            actuated.append((name, effort, velocity))
        for lname in [n for n in links if body_of[n] == b]:
            T = pose[lname]
            if lname != b:
                out.append(f'{pad}  <site name="{lname}" pos="{_nums(T[:3, 3])}" quat="{_nums(matrix_to_quat(T[:3, :3]))}" size="0.01"/>')
            for k, (G, geom) in enumerate(links[lname].collisions):
                out.append(pad + "  " + _geom(f"{lname}" if k == 0 else f"{lname}_{k}", T, G, geom, links[lname]))
        if b == tray_body:
            hx, hy, hz = (s / 2.0 for s in TRAY_SIZE)
            m = TRAY_MASS
            out.append(f'{pad}  <body name="tray" pos="{_nums(tray_T[:3, 3])}" quat="{_nums(matrix_to_quat(tray_T[:3, :3]))}">')
            out.append(f'{pad}    <inertial pos="0 0 0" mass="{_num(m)}" diaginertia="'
                       f'{_nums([m / 3 * (hy**2 + hz**2), m / 3 * (hx**2 + hz**2), m / 3 * (hx**2 + hy**2)])}"/>')
            out.append(f'{pad}    <geom name="tray" type="box" size="{_nums([hx, hy, hz])}" rgba="0.3 0.3 0.9 1"/>')
            out.append(f'{pad}    <site name="tray_top" pos="0 0 {_num(hz)}" size="0.01"/>')
            out.append(f'{pad}  </body>')
        for c in [c for c in order if c in body_parent and body_parent[c][0] == b]:
            write_body(c, depth + 1)
        out.append(f"{pad}</body>")

    write_body(order[0], 2)
    out.append("  </worldbody>")
    out.append("  <actuator>")
    out += [f'    <motor name="{n}" joint="{n}" ctrlrange="{_num(-e)} {_num(e)}" ctrllimited="true" gear="1"/>' for n, e, _ in actuated]
    out.append("  </actuator>")
    out.append("  <custom>")
    out += [f'    <numeric name="velocity_limit:{n}" data="{_num(v)}"/>' for n, _, v in actuated]
    out.append("  </custom>")
    out.append("</mujoco>")
    return "\n".join(out) + "\n"


def _geom(name: str, link_T: np.ndarray, G: np.ndarray, geom: ET.Element, link: _Link) -> str:
    """One collision geom of ``link`` (at ``link_T`` in its body; the geom at ``G`` in the link); a
    mesh becomes the link's inertia-equivalent box, at its CoM, along its principal axes."""
    shape = geom[0]
    T = link_T @ G
    pos, R = T[:3, 3], T[:3, :3]
    if shape.tag == "box":
        kind = f'type="box" size="{_nums(_floats(shape.get("size"), 3) / 2.0)}"'
    elif shape.tag in ("cylinder", "capsule"):
        kind = f'type="{shape.tag}" size="{_num(float(shape.get("radius")))} {_num(float(shape.get("length")) / 2.0)}"'
    elif shape.tag == "sphere":
        kind = f'type="sphere" size="{_num(float(shape.get("radius")))}"'
    else:
        if link.mass <= 0:
            return f"<!-- {name}: the mesh collision of a massless link, dropped -->"
        half, V = _box_from_inertia(link.mass, link.inertia)
        pos, R = link_T[:3, :3] @ link.com + link_T[:3, 3], link_T[:3, :3] @ V
        kind = f'type="box" size="{_nums(half)}"'
    return f'<geom name="{name}" {kind} pos="{_nums(pos)}" quat="{_nums(matrix_to_quat(R))}"/>'
