"""Figures of one episode, drawn from its log: object path, tray forces vs cones, robustness H,
base height and joint speeds."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .metrics import inverse_robustness  # noqa: E402


def plot_episode(log: dict, out_dir: str | Path) -> list[Path]:
    """Write PNG and SVG figures of an episode log into ``out_dir``; return the PNG paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = log["t"]
    mu = float(log["mu"])
    paths = []

    fig = plt.figure(figsize=(11, 4.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    p, r = log["object_pos"], log["object_pos_ref"]
    ax.plot(r[:, 0], r[:, 1], r[:, 2], "k--", label="reference")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "r", label="object")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    cx = float(np.mean(r[:, 0]))
    ax.set_xlim(cx - 0.25, cx + 0.25)  # metric scale across the path, not millimetre noise
    ax.legend()
    ax.set_title("Object path in {W}")
    for k, name in enumerate("xyz"):
        a = fig.add_subplot(3, 2, 2 * (k + 1))
        a.plot(t, r[:, k], "k--", lw=1)
        a.plot(t, p[:, k], "r", lw=1)
        a.set_ylabel(f"{name} (m)")
        if k == 2:
            a.set_xlabel("time (s)")
    fig.tight_layout()
    paths.append(_save(fig, out / "object_path"))

    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for name, forces, ax in (("QP", log["tray_forces_qp"], axes[0]), ("simulator", log["tray_forces_sim"], axes[1])):
        fn = forces[..., 2]
        ft = np.linalg.norm(forces[..., :2], axis=-1)
        present = np.linalg.norm(forces, axis=-1) > 1e-9
        ratio = np.where(present, ft / np.where(fn > 1e-9, fn, np.inf), np.nan)
        ax.plot(t, ratio, lw=0.8)
        ax.axhline(mu, color="k", ls="--", label=f"cone boundary mu = {mu:g}")
        ax.set_ylabel("|f_t| / f_n")
        ax.set_title(f"Tray contact forces ({name}) against the friction cone")
        ax.legend(loc="upper right")
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    paths.append(_save(fig, out / "tray_forces"))

    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(t, inverse_robustness(log["tray_forces_qp"], mu, 4.0), label="QP forces (lambda = 4)")
    ax.plot(t, inverse_robustness(log["tray_forces_sim"], mu), label="simulator forces", alpha=0.7)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("1/H (rad^2)")
    ax.set_title("Robustness measure 1/H (larger: farther from the cone boundary)")
    ax.legend()
    fig.tight_layout()
    paths.append(_save(fig, out / "robustness"))

    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axes[0].plot(t, log["base_pos"][:, 2])
    axes[0].set_ylabel("base height (m)")
    axes[1].plot(t, np.abs(log["joint_vel"]).max(axis=1))
    axes[1].axhline(6.0, color="k", ls="--", label="limit 6 rad/s")
    axes[1].set_ylabel("max |q_dot| (rad/s)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend()
    fig.tight_layout()
    paths.append(_save(fig, out / "base_and_joints"))
    return paths


def _save(fig, stem: Path) -> Path:
    fig.savefig(stem.with_suffix(".png"), dpi=110)
    fig.savefig(stem.with_suffix(".svg"))
    plt.close(fig)
    return stem.with_suffix(".png")
