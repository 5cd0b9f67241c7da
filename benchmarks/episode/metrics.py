"""Episode metrics (paper V.B) and the episode status, computed from a run log by one function.

:func:`compute_metrics` reads only the log's arrays and scalars (see :mod:`benchmarks.episode.recorder` and
docs/usage.md), so anyone can recompute a summary from a saved ``.npz`` log.

- R: the time average of 1/H, H = (1/lambda) sum_i 1/((theta - alpha_i)(theta + alpha_i)),
  theta = atan(mu) of the true cone, alpha_i the angle between the tray normal and force i. A tick
  with a force on or outside the cone has 1/H = 0 (no margin). Reported from the QP's four vertex
  forces (``R``, lambda = 4; nan for a controller that reports none) and from the simulator's
  tray/object contact forces (``R_sim``, lambda = their number at that tick).
- T: the time average of ||p_b,ref - p_b||.
- S: t_f / integral of ||V_dot_b|| dt, V_b the object's 6-D twist.
- slip_max_m: the largest in-plane displacement of the object's CoM in the tray frame since t = 0.
- the status: the run's physical outcome, the first failure event (:mod:`benchmarks.episode.stop`),
  else ``success``; failed QP ticks are counted (``qp_failures``), not a status.
"""

from __future__ import annotations

import numpy as np

from .stop import CONTROLLER_STOPPED, FAILURES, GOAL_TOLERANCE_M, STATUS_RULE, failure_events, tilt_angle


def inverse_robustness(forces: np.ndarray, mu: float, lam: float | np.ndarray | None = None) -> np.ndarray:
    """1/H per tick for forces (T, n, 3) in the tray frame; rows of zeros are absent contacts.

    ``lam`` defaults to the number of present contacts at each tick.
    """
    f = np.asarray(forces, float)
    norm = np.linalg.norm(f, axis=-1)
    present = norm > 1e-9
    theta = np.arctan(mu)
    alpha = np.arccos(np.clip(np.where(present, f[..., 2] / np.where(present, norm, 1.0), 1.0), -1.0, 1.0))
    margin = (theta - alpha) * (theta + alpha)
    outside = np.any(present & (margin <= 0), axis=-1)
    terms = np.where(present, 1.0 / np.where(margin > 0, margin, np.inf), 0.0)
    n = present.sum(axis=-1)
    lam = np.where(n > 0, n, 1) if lam is None else lam
    H = terms.sum(axis=-1) / lam
    inv = np.where((n > 0) & ~outside & (H > 0), 1.0 / np.where(H > 0, H, 1.0), 0.0)
    return inv


def object_in_tray(log: dict) -> np.ndarray:
    """Object CoM position in the tray contact frame (T, 3)."""
    from robots.state import quat_wxyz_to_matrices

    d = log["object_pos"] - log["tray_pos"]
    return np.einsum("tji,tj->ti", quat_wxyz_to_matrices(log["tray_quat_wxyz"]), d)


def compute_metrics(log: dict) -> dict:
    """All summary metrics and the status of an episode, from its log."""
    t = np.asarray(log["t"])
    n = t.size
    dt = float(log["dt"])
    scenario = str(log["scenario"])
    mu, side = float(log["mu"]), float(log["side"])
    out: dict = {}
    if n == 0:
        return {"status": "error", "success": False}
    inv_qp = inverse_robustness(log["tray_forces_qp"], mu, 4.0)
    inv_sim = inverse_robustness(log["tray_forces_sim"], mu)
    # a controller that reports no tray forces (not a QP of them) has no R
    out["R"] = float(np.mean(inv_qp)) if np.any(log["tray_forces_qp"]) else float("nan")
    out["R_sim"] = float(np.mean(inv_sim))
    err = np.linalg.norm(log["object_pos_ref"] - log["object_pos"], axis=1)
    out["T"] = float(np.mean(err))
    acc = np.linalg.norm(log["object_acc"], axis=1)
    duration = n * dt
    integral = float(np.sum(acc) * dt)
    out["S"] = float(duration / integral) if integral > 0 else float("inf")
    rel = object_in_tray(log)
    slip = np.linalg.norm(rel[:, :2] - rel[0, :2], axis=1)
    out["slip_max_m"] = float(slip.max())
    goal = np.asarray(log["object_goal"])
    out["object_goal_error_m"] = float(np.linalg.norm(log["object_pos"][-1] - goal))
    out["qp_failures"] = int(np.sum(log["qp_status"] != 0))
    out["peak_joint_speed"] = float(np.max(np.abs(log["joint_vel"]))) if "joint_vel" in log else float("nan")
    base_z = log["base_pos"][:, 2]
    tilt = tilt_angle(log["base_quat_wxyz"])
    out["base_min_height_m"] = float(base_z.min())
    out["base_max_tilt_deg"] = float(np.rad2deg(tilt.max()))
    events = failure_events(rel, base_z, tilt, log["wall_contact"], side, scenario)
    first = {k: int(np.argmax(v)) for k, v in events.items() if np.any(v)}
    if str(log.get("stop_reason", "")).startswith(CONTROLLER_STOPPED):
        first[CONTROLLER_STOPPED] = n - 1
    elif scenario != "stand" and out["object_goal_error_m"] > GOAL_TOLERANCE_M:
        first["timeout"] = n - 1
    out["dropped"] = bool(np.any(events["drop"]))
    out["fell"] = bool(np.any(events["fall"]))
    out["wall_contact"] = bool(np.any(events["wall_contact"]))
    if first:
        out["status"] = min(first, key=lambda k: (first[k], FAILURES.index(k)))
        out["failure_time_s"] = float(t[first[out["status"]]])
    else:
        out["status"] = "success"
    out["success"] = out["status"] == "success"
    out["status_rule"] = STATUS_RULE
    return out
