"""One case, several planners: tray tilt and tray-force angle against the friction cone over time.

    waiter hard-case --out results/planners_hard/hard_case --set object.friction=0.2 --set object.mass=1.0 ...

Runs the episode once per planner (``--planners paper,quintic,ocp,paper+mpc``: an object planner,
``+mpc`` for the model-predictive CoM planner) and plots, per planner: the
tray's tilt from level (deg), and the largest angle between a tray contact force and the tray
normal (QP forces and the simulator's), against the cone's half-angle atan(mu) and the inner
pyramid's face angle atan(mu cos(pi / k)). PNG + SVG, and a CSV of the curves' summary.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..config import load_config
from ..episode import run_episode
from ..episode.stop import tilt_angle


MIN_FORCE_N = 0.05
"""Contact forces below this are left out of the angle (the simulator reports vanishing forces of
arbitrary direction at a vertex that is about to lift or touch)."""


def force_angle_deg(forces: np.ndarray) -> np.ndarray:
    """Largest angle (deg) between any force above MIN_FORCE_N (T, n, 3) and the normal, per tick."""
    norm = np.linalg.norm(forces, axis=-1)
    ang = np.degrees(np.arctan2(np.linalg.norm(forces[..., :2], axis=-1), forces[..., 2]))
    return np.where(norm > MIN_FORCE_N, ang, 0.0).max(axis=-1)


def main(argv: list[str] | None = None, prog: str = "waiter hard-case") -> int:
    from .args import parser

    args = parser("hard-case", prog, __doc__.split("\n")[0]).parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n.strip() for n in args.planners.split(",") if n.strip()]
    fig, axes = plt.subplots(2, len(names), figsize=(5.0 * len(names), 6.0), sharex=True, squeeze=False)
    lines = ["planner,status,success,slip_mm,R,max_tilt_deg,max_qp_force_angle_deg,max_sim_force_angle_deg,cone_deg"]
    for j, name in enumerate(names):
        obj_planner, _, com = name.partition("+")
        cfg = load_config(None, [*args.set, f"planner.name={obj_planner}", f"planner.com={'mpc' if com else 'offset'}"])
        s = run_episode(cfg, keep_log=True)
        L = s.log
        mu, k = cfg.object.friction, cfg.controller.cone_edges
        t = L["t"]
        tilt = np.degrees(tilt_angle(L["tray_quat_wxyz"]))
        a_qp, a_sim = force_angle_deg(L["tray_forces_qp"]), force_angle_deg(L["tray_forces_sim"])
        cone = np.degrees(np.arctan(mu))
        face = np.degrees(np.arctan(mu * np.cos(np.pi / k)))
        axes[0, j].plot(t, tilt, color="tab:purple")
        axes[0, j].set_ylabel("tray tilt from level (deg)")
        axes[0, j].set_title(f"planner {name}: {s['status']}, slip {s['slip_max_m'] * 1e3:.1f} mm, R {s['R']:.3f}")
        axes[1, j].plot(t, a_sim, lw=0.6, color="tab:orange", label="simulator forces")
        axes[1, j].plot(t, a_qp, lw=0.8, color="tab:blue", label="QP forces")
        axes[1, j].axhline(cone, color="k", ls="--", label=f"cone atan(mu) = {cone:.1f} deg")
        axes[1, j].axhline(face, color="gray", ls=":", label=f"inner pyramid face, k = {k}")
        axes[1, j].set_ylim(0, 1.5 * cone)
        axes[1, j].set_xlabel("time (s)")
        axes[1, j].set_ylabel("largest tray-force angle from the normal (deg)")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
        lines.append(f"{name},{s['status']},{s['success']},{s['slip_max_m'] * 1e3:.3f},{s['R']:.4f},{tilt.max():.2f},{a_qp.max():.2f},{a_sim.max():.2f},{cone:.2f}")
        print(lines[-1], file=sys.stderr)
    axes[1, 0].legend(fontsize=7, loc="upper right")
    c = cfg
    fig.suptitle(f"object m = {c.object.mass} kg, mu = {c.object.friction}, d = {c.object.side} m, planner.speed = {c.planner.speed} m/s")
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(out.with_suffix(f".{ext}"), dpi=130, bbox_inches="tight")
    out.with_suffix(".csv").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
