"""Every registered solver may be shared by threads: each call's result equals the serial one."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import singav
from singav.baselines import registry

THREADS = 4


def _inputs(arm: singav.Arm, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(7)
    Q = arm.random_configurations(n, rng)
    TW = rng.normal(scale=[0.1, 0.1, 0.1, 0.5, 0.5, 0.5], size=(n, 6))
    return Q, TW


def _rates(solver, Q: np.ndarray, TW: np.ndarray) -> np.ndarray:
    out = np.full(Q.shape, np.nan)
    for i, (q, tw) in enumerate(zip(Q, TW, strict=True)):
        try:
            out[i] = solver.joint_velocity(q, tw)
        except singav.SingavError:
            pass  # the same refusal must happen in every thread
    return out


def _cases() -> list[tuple[str, str]]:
    """Every registered solver the arm's family offers, on a PUMA and a UR arm."""
    return [(robot, name) for robot in ("paper6r", "ur5") for name in registry.names()
            if registry.offered(singav.load(robot), name)]


@pytest.mark.parametrize("robot, name", _cases())
def test_a_solver_shared_by_threads_gives_the_serial_results(robot, name):
    arm = singav.load(robot)
    solver = singav.solvers(arm, [name])[name]
    n = 1000 if name == "qp" else 300
    Q, TW = _inputs(arm, n)
    serial = _rates(solver, Q, TW)
    results: list[np.ndarray | None] = [None] * THREADS
    errors: list[BaseException] = []
    start = threading.Barrier(THREADS)

    def work(k: int) -> None:
        try:
            order = np.roll(np.arange(n), k * n // THREADS)  # every thread on other rows first
            start.wait()
            out = np.full(Q.shape, np.nan)
            out[order] = _rates(solver, Q[order], TW[order])
            results[k] = out
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for out in results:
        np.testing.assert_array_equal(out, serial)
