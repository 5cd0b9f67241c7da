"""Named solver-settings profiles: one set of accuracy targets, translated to each backend's options.

A comparison of solvers compares their settings too unless every backend is asked for the same
accuracy. A profile states that accuracy once (``controller.solver_settings``); :func:`backend_options`
spells it in each backend's own option names. A backend with relative tolerances gets the same
target for them (these QPs mix forces of hundreds of newtons with accelerations of a few m/s^2: a
purely absolute 1e-7 stalls ADMM solvers for thousands of iterations):

=============  ==============================================================================
profile        targets
=============  ==============================================================================
closed_loop    primal feasibility, dual feasibility and duality gap 1e-7: the project's profile
               and ``controller.solver_settings``'s default (what the closed loop needs: the
               controller's own acceptance check is ``controller.residual_tol``)
default        each backend's own default tolerances (only the safety caps below are set)
low_accuracy   1e-3 for all three
mid_accuracy   1e-6 for all three
high_accuracy  1e-9 for all three
=============  ==============================================================================

``default``, ``low_accuracy``, ``mid_accuracy`` and ``high_accuracy`` are qpbenchmark's settings,
with its names, meanings and tolerances, so that a table of this project and one of qpbenchmark
(``waiter qpbenchmark``) mean the same by a name. One difference: where qpbenchmark leaves a
backend's relative tolerances at 0, a profile here gives them its target too (the reason above).
Before version 0.4 the names meant other things (:data:`RENAMED`); stored configs that use them
are read under today's names (``benchmarks.config``), and run ids do not change.

Every profile caps the work of one solve (``max_iter`` iterations, ``time_limit_s`` seconds) so
that an infeasible QP fails in bounded time instead of stalling the loop; these caps are safety
limits, not accuracy settings. The time cap is 1 s, far above any solve of these QPs: a cap near
the solve times (it was 0.1 s) binds when the process is descheduled on a machine loaded past its
cores (solves of 5-10 ms took 105-125 ms there), and a run's outcome then depends on the load.

Active-set solvers without an accuracy target (quadprog, qpOASES) solve each QP to working
precision whatever the profile; DAQP takes the primal target (its dual tolerance is a pivoting
threshold, left at DAQP's default). The profile's name and targets are recorded in every run
summary and campaign row (``controller.solver_settings``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Profile:
    """Accuracy targets (None: the backend's default) and the safety caps of one solve."""

    primal: float | None
    dual: float | None
    gap: float | None
    max_iter: int = 20000
    time_limit_s: float = 1.0

    def describe(self) -> dict:
        return asdict(self)


PROFILES: dict[str, Profile] = {
    "closed_loop": Profile(1e-7, 1e-7, 1e-7),
    "default": Profile(None, None, None),
    "low_accuracy": Profile(1e-3, 1e-3, 1e-3),
    "mid_accuracy": Profile(1e-6, 1e-6, 1e-6),
    "high_accuracy": Profile(1e-9, 1e-9, 1e-9),
}
CLOSED_LOOP = "closed_loop"
"""The project's profile: every solver's default settings argument and ``controller.solver_settings``'s default."""
RENAMED: dict[str, str | None] = {"default": "closed_loop", "backend": "default", "low_accuracy": None,
                                  "high_accuracy": "high_accuracy"}
"""The profile names before version 0.4 and today's name of the same targets (None: no profile has
them now; the old ``low_accuracy`` was 1e-4, between today's ``low_accuracy`` and ``mid_accuracy``)."""

# backend: {target: option name}; "rel" names the backend's relative tolerances, given the primal target. Targets: primal, dual, gap, max_iter, time_limit_s.
OPTION_NAMES: dict[str, dict[str, str | tuple[str, ...]]] = {
    "daqp": {"primal": "primal_tol", "max_iter": "iter_limit", "time_limit_s": "time_limit"},
    "osqp": {"primal": "eps_abs", "rel": "eps_rel", "max_iter": "max_iter", "time_limit_s": "time_limit"},
    "proxqp": {"primal": "eps_abs", "rel": "eps_rel", "max_iter": "max_iter"},
    "piqp": {"primal": "eps_abs", "gap": "eps_duality_gap_abs", "rel": ("eps_rel", "eps_duality_gap_rel"),
             "max_iter": "max_iter"},
    "clarabel": {"primal": "tol_feas", "gap": "tol_gap_abs", "rel": "tol_gap_rel", "max_iter": "max_iter",
                 "time_limit_s": "time_limit"},
    "highs": {"primal": "primal_feasibility_tolerance", "dual": "dual_feasibility_tolerance",
              "max_iter": "qp_iteration_limit", "time_limit_s": "time_limit"},
    "scs": {"primal": "eps_abs", "rel": "eps_rel", "max_iter": "max_iters", "time_limit_s": "time_limit_secs"},
    "qpalm": {"primal": "eps_abs", "rel": "eps_rel", "max_iter": "max_iter"},
    "ecos": {"primal": "feastol", "gap": "abstol", "rel": "reltol", "max_iter": "max_iters"},
    "cvxopt": {"primal": "feastol", "gap": "abstol", "rel": "reltol", "max_iter": "maxiters"},
    "qrqp": {"primal": "constr_viol_tol", "dual": "dual_inf_tol", "max_iter": "max_iter"},
}
"""Option names per backend (CasADi's conic plugins for osqp, proxqp, highs and daqp take the same
names in a dictionary under the plugin's name; qrqp is CasADi's own)."""


def profile(name: str) -> Profile:
    """The profile ``name`` (validated by the config against :data:`PROFILES`)."""
    return PROFILES[name]


def backend_options(backend: str, name: str) -> dict:
    """The options that ask ``backend`` for profile ``name``'s accuracy (empty for a backend
    without tolerances, e.g. quadprog)."""
    prof, names = PROFILES[name], OPTION_NAMES.get(backend, {})
    out: dict = {}
    for target in ("primal", "dual", "gap", "max_iter", "time_limit_s"):
        value = getattr(prof, target)
        if target in names and value is not None:
            out[names[target]] = value
    if "rel" in names and prof.primal is not None:
        rel = names["rel"]
        for key in (rel,) if isinstance(rel, str) else rel:
            out[key] = prof.primal
    return out
