"""The registry of every solver singav compares: the paper's method in its variants, then the
baselines. Adding a baseline is its module plus one line in :data:`BASELINES`.

Every entry builds a :class:`singav.VelocitySolver` for an arm. Each solver describes itself
(``describe()``, ``bench_calls``, ``nominal_call_us``), so the experiment harness and the
benchmark need no solver names of their own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from singav import _validate
from singav.arms.arm import Arm
from singav.baselines import pink_ik
from singav.baselines.casadi_qp import CasadiQP
from singav.baselines.direct import DirectInverse
from singav.baselines.dls import DLS
from singav.baselines.jparse import JParse
from singav.baselines.manipulability import ManipulabilityGradient
from singav.baselines.nullspace import QD0
from singav.baselines.pink_ik import PinkIK
from singav.baselines.sdls import SDLS
from singav.baselines.selective import SelectiveDamping
from singav.baselines.servo import ServoScaling
from singav.baselines.task_priority import TaskPriority
from singav.params import DampingParams
from singav.separation import SeparationSolver
from singav.solver import VelocitySolver

SolverFactory = Callable[[Arm], VelocitySolver]

#: The paper's method: registry name → (reciprocal, variant) of :class:`SeparationSolver`.
SEPARATION: dict[str, tuple[str, str]] = {
    "sep-exact": ("exact", "paper"),
    "sep-dr": ("dr", "paper"),
    "sep-edr": ("edr", "paper"),
    "sep-dr-dir": ("dr", "direction"),
    "sep-edr-dir": ("edr", "direction"),
}

#: The separation with the family's rule on its extra task coordinate (singav's own; SRS
#: arms: the ψ̇ rule against the shoulder factor, docs/srs.md eq. 17): name → (reciprocal,
#: variant), offered where the family has such a rule (:meth:`ArmFamily.task_rule`).
SEPARATION_RULE: dict[str, tuple[str, str]] = {
    "sep-exact-psi": ("exact", "direction"),
    "sep-edr-dir-psi": ("edr", "direction"),
}

#: The baselines: registry name → class, built with its documented defaults.
BASELINES: dict[str, Callable[[Arm], VelocitySolver]] = {
    "direct": DirectInverse,
    "dls": DLS,
    "selective": SelectiveDamping,
    "sdls": SDLS,
    "qp": CasadiQP,
    "jparse": JParse,
    "servo": ServoScaling,
    "task-priority": TaskPriority,
    "manip-grad": ManipulabilityGradient,
    "pink": PinkIK,
}
#: The redundant-arm methods: built by default only for arms of more than six joints (on six
#: joints they add nothing to the others: the null space is empty), and by name for any arm;
#: ``pink`` only where it is installed (:func:`singav.baselines.pink_ik.available`).
REDUNDANT = ("task-priority", "manip-grad", "pink")


#: The baselines that step once per control period, by registry name: their factory with the
#: period (s) (SDLS: Buss & Kim's γ_max bounds the joint change of one update, so ``dt`` is
#: the control period in closed loop and the sampling step along a path). The harness always
#: passes it (:func:`solvers`, ``period=``); without it they keep their class defaults.
PERIODIC: dict[str, Callable[..., VelocitySolver]] = {
    "sdls": lambda arm, period, **kw: SDLS(arm, dt=period, **kw),
}


def takes_period(name: str) -> bool:
    """Whether the solver of registry name ``name`` steps once per control period
    (:data:`PERIODIC`), so that its harness runs pass the period.
    """
    return name in PERIODIC


def solver_factories(params: str | DampingParams = "default", qd0: QD0 = None,
                     period: float | None = None) -> dict[str, SolverFactory]:
    """Every solver by registry name: the separation variants with the damping ``params`` (a
    preset name or :class:`~singav.DampingParams`), then the baselines; with the null-space
    task ``qd0`` (rad/s, (n,), or a function of q) for the solvers that take one, the others
    refusing it by name (``ValueError``); with ``period`` (s), the solvers of
    :data:`PERIODIC` step once per period.
    """
    def separation(reciprocal: str, variant: str) -> SolverFactory:
        def build(arm: Arm) -> VelocitySolver:
            if qd0 is not None:
                raise ValueError(f"sep-{reciprocal} (SeparationSolver) does not support a "
                                 "null-space task: qd0 must be None")
            return SeparationSolver(arm, reciprocal=reciprocal, params=params,
                                    variant=_family_variant(arm, reciprocal, variant))
        return build

    def baseline(cls: Callable[..., VelocitySolver]) -> SolverFactory:
        def build(arm: Arm) -> VelocitySolver:
            kw: dict[str, Any] = {} if qd0 is None else {"qd0": qd0}
            return cls(arm, **kw)
        return build

    def periodic(name: str, period: float) -> SolverFactory:
        def build(arm: Arm) -> VelocitySolver:
            kw: dict[str, Any] = {} if qd0 is None else {"qd0": qd0}
            return PERIODIC[name](arm, period, **kw)
        return build

    def with_rule(reciprocal: str, variant: str) -> SolverFactory:
        def build(arm: Arm) -> VelocitySolver:
            if qd0 is not None:
                raise ValueError(f"sep-{reciprocal}-psi (SeparationSolver) does not support a "
                                 "null-space task: qd0 must be None")
            rule = None if arm.family is None else arm.family.task_rule()
            if rule is None and arm.family is not None:  # without a family: PatternError below
                raise ValueError(f"{arm.name}: its family has no rule on an extra task "
                                 "coordinate (the -psi solvers serve SRS arms)")
            return SeparationSolver(arm, reciprocal=reciprocal, params=params,
                                    variant=variant, rule=rule)
        return build

    out = {name: separation(r, v) for name, (r, v) in SEPARATION.items()}
    out.update({name: with_rule(r, v) for name, (r, v) in SEPARATION_RULE.items()})
    out.update({name: baseline(cls) for name, cls in BASELINES.items()})
    if period is not None:
        out.update({name: periodic(name, period) for name in PERIODIC})
    return out


def _family_variant(arm: Arm, reciprocal: str, variant: str) -> str | None:
    """The :class:`SeparationSolver` variant of registry entry (``reciprocal``, ``variant``)
    on ``arm``: ``variant`` where the arm's family offers it; else None (the family's first
    variant) for the exact reciprocal (its rates do not depend on the variant) and for the
    family-neutral names ``sep-dr``, ``sep-edr`` (variant "paper": the paper's DR / EDR
    method in the arm's own form, e.g. the direction form on UR arms).

    Raises:
        ValueError: for a variant-specific name (``-dir``) the family does not offer, naming
            the family-neutral one.
    """
    fam = arm.family
    if fam is None or variant in fam.variants:
        return variant
    if reciprocal == "exact" or variant == "paper":
        return None
    raise ValueError(f"sep-{reciprocal}-dir: the {fam.name} family has no {variant!r} variant "
                     f"(it offers {list(fam.variants)}); use sep-{reciprocal}, its "
                     f"{reciprocal.upper()} form")


def offered(arm: Arm, name: str) -> bool:
    """Whether the arm's family offers the separation variant of registry entry ``name``
    (``arm.family.variants``; the exact reciprocal takes the family's own variant, as its
    rates do not depend on it); True for every baseline (they need only the Jacobian), and only
    for them on an arm without a family; the redundant-arm methods (:data:`REDUNDANT`) on arms
    of more than six joints; the ``-psi`` solvers (:data:`SEPARATION_RULE`) on arms whose
    family has a rule on an extra task coordinate (SRS arms).
    """
    if name in REDUNDANT:
        return arm.n_joints > 6 and (name != "pink" or pink_ik.available())
    if name in SEPARATION_RULE:
        return arm.family is not None and arm.family.task_rule() is not None
    if name not in SEPARATION:
        return True
    if arm.family is None:
        return False
    reciprocal, variant = SEPARATION[name]
    return reciprocal == "exact" or variant in arm.family.variants


def paper_trio(arm: Arm) -> tuple[str, str, str]:
    """The paper's three methods (direct inversion, DR, EDR; its Fig. 4) for ``arm``: the
    registry names of the exact, DR and EDR separation solvers in the first variant the arm's
    family offers (PUMA: ``sep-exact``, ``sep-dr``, ``sep-edr``; UR: the ``-dir`` forms; the
    PUMA names for an arm without a family, which has none of them).
    """
    variant = arm.family.variants[0] if arm.family is not None else "paper"
    dr, edr = (n for n, (r, v) in SEPARATION.items() if r != "exact" and v == variant)
    return ("sep-exact", dr, edr)


def names() -> list[str]:
    """Registry names of every solver, in registry order."""
    return [*SEPARATION, *SEPARATION_RULE, *BASELINES]


def _as_names(names_: str | Iterable[str] | None) -> list[str] | None:
    if names_ is None:
        return None
    if isinstance(names_, str):
        return [names_]
    try:
        out = list(names_)
    except TypeError:
        raise ValueError(f"solver names must be a name or a list of names, got "
                         f"{type(names_).__name__}") from None
    if not all(isinstance(n, str) for n in out):
        raise ValueError(f"solver names must be strings, got {out!r}")
    return out


def solvers(arm: Arm, names: str | Iterable[str] | None = None,
            params: str | DampingParams = "default", qd0: QD0 = None,
            period: float | None = None) -> dict[str, VelocitySolver]:
    """Build every solver (or those in ``names``) for ``arm`` with documented defaults; the
    separation solvers use the damping ``params`` (default: the per-robot "default" preset;
    "paper" for the paper's own numbers); with ``period`` (s, > 0), the solvers that step once
    per control period (:data:`PERIODIC`: SDLS) step once per ``period``. Without ``names``,
    only the separation variants the arm's family offers (:func:`offered`; UR arms:
    ``sep-exact``, ``sep-dr-dir``, ``sep-edr-dir``). By name, ``sep-dr`` and ``sep-edr`` are
    family-neutral: the DR / EDR separation in the family's first variant (the paper's on
    PUMA arms, the direction form on UR arms, where they equal ``sep-dr-dir``,
    ``sep-edr-dir``). ``qd0``: the null-space task of every
    solver built (:func:`solver_factories`).

    Raises:
        ValueError: for an unknown solver name, listing the known ones, an ``arm`` that is
            not a :class:`singav.Arm`, or a ``period`` that is not > 0.
    """
    if not isinstance(arm, Arm):
        raise ValueError(f"arm must be a singav.Arm, got {type(arm).__name__}")
    if period is not None:
        period = _validate.positive(period, "period")
    fac = solver_factories(params, qd0, period)
    wanted = _as_names(names)
    if wanted is None:  # every solver the arm's family can build (its elbow variants)
        wanted = [n for n in fac if offered(arm, n)]
    unknown = [n for n in wanted if n not in fac]
    if unknown:
        raise ValueError(f"unknown solver(s) {unknown}; known: {', '.join(fac)}")
    return {n: fac[n](arm) for n in wanted}
