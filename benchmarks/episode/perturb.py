"""Seeded physical perturbations of an episode (the ``[perturb]`` section; all off by default).

Campaign repetitions differ only by ``scenario.seed``; with perturbations on, each seed draws:

- a start pose offset of the robot and the object together: x, y uniform in +-``pose_offset_m``
  and a heading (yaw about the base) uniform in +-``pose_offset_deg``;
- a placement error of the object on the tray, uniform in +-``object_offset_m`` along the tray's
  x and y. The controller estimates the object's pose from the tray (it has no object sensor), so
  this is the noise on the object pose: the controller believes the cube is centred;
- Gaussian noise on the measured state each tick: joint positions (``joint_pos_noise`` rad),
  joint velocities (``joint_vel_noise`` rad/s) and the base twist (``base_vel_noise`` m/s, rad/s);
- one horizontal push at the trunk of magnitude uniform in [0, ``push_max_n``] N, a uniform
  direction, ``push_duration_s`` long, starting at a uniform time in the middle 80 % of the walk;
- optionally a one-tick actuation delay and Gaussian torque noise (``torque_noise_nm``).

Each kind draws from its own stream of ``numpy.random.SeedSequence(seed)``, so turning one on does
not change the draws of the others; the object's trajectory is planned from where the object
really starts (as a robot plans from its measured state); and the same config and seed give the same episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.scenes import Scene


@dataclass
class PerturbConfig:
    pose_offset_m: float = 0.0
    """Start offset of robot and object together: x and y uniform in +- this (m)."""
    pose_offset_deg: float = 0.0
    """Start heading offset (yaw about the base) uniform in +- this (degrees)."""
    object_offset_m: float = 0.0
    """Placement error of the object on the tray, uniform in +- this along the tray's x and y (m); the controller believes the object centred."""
    joint_pos_noise: float = 0.0
    """Standard deviation of the Gaussian noise on the measured joint positions (rad), each tick."""
    joint_vel_noise: float = 0.0
    """Standard deviation of the noise on the measured joint velocities (rad/s), each tick."""
    base_vel_noise: float = 0.0
    """Standard deviation of the noise on the measured base twist (m/s and rad/s), each tick."""
    push_max_n: float = 0.0
    """Largest magnitude of the one random horizontal push at the trunk (N); its direction and start (middle 80 % of the walk) are drawn too."""
    push_duration_s: float = 0.1
    """Length of the random push (s)."""
    actuation_delay: bool = False
    """Apply each tick's torques one tick late."""
    torque_noise_nm: float = 0.0
    """Standard deviation of the Gaussian noise on the applied torques (N m)."""

    def validate(self) -> "PerturbConfig":
        from robots.errors import ParameterError

        for name, value in vars(self).items():
            if not isinstance(value, bool) and not (math.isfinite(value) and value >= 0):
                raise ParameterError(f"perturb.{name}", value, "a finite number >= 0 (0 turns it off)")
        return self


class Perturbations:
    """The draws of one episode, applied by the scenario runner at the start and every tick."""

    def __init__(self, cfg: PerturbConfig, seed: int) -> None:
        self.cfg = cfg
        start, obj, meas, push, torque = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5))
        self.offset_xy = start.uniform(-1.0, 1.0, 2) * cfg.pose_offset_m
        self.offset_yaw = np.deg2rad(start.uniform(-1.0, 1.0) * cfg.pose_offset_deg)
        self.object_xy = obj.uniform(-1.0, 1.0, 2) * cfg.object_offset_m
        self._meas, self._torque = meas, torque
        mag, ang, self._push_frac = push.uniform(0.0, 1.0), push.uniform(0.0, 2.0 * np.pi), push.uniform(0.1, 0.9)
        self.push_force = np.array([np.cos(ang), np.sin(ang), 0.0]) * mag * cfg.push_max_n
        self.push_start = 0.0
        self._last_tau: np.ndarray | None = None

    def schedule_push(self, walk_duration_s: float) -> None:
        """Place the push in the middle 80 % of the walk (called once the plan is known)."""
        self.push_start = self._push_frac * walk_duration_s

    def describe(self) -> dict:
        """The drawn values (for the run summary)."""
        return {
            "pose_offset_xy_m": self.offset_xy.tolist(),
            "pose_offset_yaw_deg": float(np.rad2deg(self.offset_yaw)),
            "object_offset_xy_m": self.object_xy.tolist(),
            "push_force_n": self.push_force.tolist() if self.cfg.push_max_n > 0 else [0.0, 0.0, 0.0],
            "push_start_s": self.push_start if self.cfg.push_max_n > 0 else 0.0,
        }

    def apply_start(self, scene: Scene, base_qpos: np.ndarray) -> None:
        """Move robot and object rigidly (yaw about the base origin, then shift), then place the
        object off-centre on the tray; recompute MuJoCo's derived quantities."""
        m, d = scene.model, scene.data
        oq = scene.object_qpos
        if np.any(self.object_xy):
            R_tray = d.site_xmat[scene.tray_site].reshape(3, 3)
            d.qpos[oq : oq + 3] += R_tray @ np.array([self.object_xy[0], self.object_xy[1], 0.0])
        if np.any(self.offset_xy) or self.offset_yaw:
            c, s = np.cos(self.offset_yaw), np.sin(self.offset_yaw)
            Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            qz = np.array([np.cos(self.offset_yaw / 2), 0.0, 0.0, np.sin(self.offset_yaw / 2)])
            pivot = d.qpos[base_qpos[:3]].copy()
            shift = np.array([self.offset_xy[0], self.offset_xy[1], 0.0])
            for pos, quat in ((base_qpos[:3], base_qpos[3:7]), (np.arange(oq, oq + 3), np.arange(oq + 3, oq + 7))):
                d.qpos[pos] = pivot + Rz @ (d.qpos[pos] - pivot) + shift
                out = np.empty(4)
                mujoco.mju_mulQuat(out, qz, d.qpos[quat])
                d.qpos[quat] = out
        mujoco.mj_forward(m, d)

    def measure(self, q: np.ndarray, v: np.ndarray) -> None:
        """Add measurement noise to the state the controller sees (in place, Pinocchio layout)."""
        c = self.cfg
        if c.joint_pos_noise:
            q[7:] += self._meas.normal(0.0, c.joint_pos_noise, q.size - 7)
        if c.joint_vel_noise:
            v[6:] += self._meas.normal(0.0, c.joint_vel_noise, v.size - 6)
        if c.base_vel_noise:
            v[:6] += self._meas.normal(0.0, c.base_vel_noise, 6)

    def actuate(self, tau: np.ndarray) -> np.ndarray:
        """The torques that reach the motors this tick (delayed by one tick and/or noisy)."""
        if not (self.cfg.actuation_delay or self.cfg.torque_noise_nm):
            return tau
        out = tau.copy()
        if self.cfg.actuation_delay:
            out, self._last_tau = (self._last_tau if self._last_tau is not None else out), out
        if self.cfg.torque_noise_nm:
            out = out + self._torque.normal(0.0, self.cfg.torque_noise_nm, out.size)
        return out

    def pushes(self) -> list[tuple[float, float, np.ndarray]]:
        """The random push as (start s, end s, force N in {W}), or nothing."""
        if self.cfg.push_max_n <= 0:
            return []
        return [(self.push_start, self.push_start + self.cfg.push_duration_s, self.push_force)]
