"""The runs of a run as one compressed ``runs.npz``, and what is read back from it.

:func:`write_runs` stores every run's time series (keys :data:`RUN_KEYS`), :func:`load_runs`
loads them back as :class:`StoredRuns`, :func:`wrist_peaks` summarises the wrist rates of a
stored run (``singav reproduce``).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from singav import reciprocals as R
from singav.baselines.registry import solvers as build_solvers
from singav.experiments import scenarios
from singav.experiments.measures import measures
from singav.experiments.simulate import OUTCOMES, PathRun
from singav.utils.memory import check_allocation

if TYPE_CHECKING:
    from singav.experiments.runner import Results

Array = NDArray[np.float64]


#: Per-run arrays in ``runs.npz``, stored as ``MODE/SOLVER/KEY`` (MODE: along_path,
#: closed_loop); see :func:`write_runs`.
RUN_KEYS = ("q", "qd", "factors", "damping", "lin_err", "ang_err", "failed")
#: Most members a runs.npz may have (arrays of every run of every solver).
MAX_MEMBERS = 10_000


def _damping_of(summary: dict[str, Any], name: str, K: Array) -> Array:
    """λ_i(k_i) (m, m, 1) of a separation solver at the factors K (eq. 23, reconstructed);
    NaN for a solver without a separated damping (the baselines, the exact inverse).
    """
    d = summary["methods"].get(name, {}).get("parameters", {}).get("damping")
    if not isinstance(d, dict) or summary["methods"][name]["parameters"].get(
            "reciprocal") == "exact" or K.shape[1] != 3:  # a baseline's "damping" is its own
        return np.full(K.shape, np.nan)
    return np.column_stack([R.schedule(K[:, i], d["eps"][i], d["lam0"][i]) for i in range(3)])


def write_runs(res: Results, path: Path) -> Path:
    """Every run's time series as one compressed ``.npz`` (load it with :func:`load_runs`).

    Keys: ``t`` (N,) s; ``q_ref`` (N, 6) rad, the reference path's configurations;
    ``factors_ref`` (N, 3) its singular factors k1, k2 (m), k3 (1) (an arm without a family:
    (N, 1), σ_6 of its Jacobian, :mod:`singav.experiments.measures`); ``meta``, a JSON string
    (scenario, robot, damping preset with ε and λ0, closed-loop settings, solver names); and
    per solver and mode ``MODE/SOLVER/KEY`` with MODE ``along_path`` or ``closed_loop``:

    - ``q`` (N, 6) rad (closed loop only; along the path the configurations are ``q_ref``);
    - ``qd`` (N, 6) rad/s, NaN where the solver failed (closed loop: after the failure);
    - ``factors`` (N, 3) k1, k2 (m), k3 (1) at ``q`` (closed loop only; along the path
      ``factors_ref``);
    - ``damping`` (N, 3) λ1, λ2 (m), λ3 (1) of the separation solvers' schedule at those
      factors (eq. 23, reconstructed; 0 outside the regions), NaN for the other solvers;
    - ``lin_err`` (N,) m/s and ``ang_err`` (N,) rad/s along the path: |J q̇ − ẋ|, linear and
      angular parts; in closed loop the pose errors, m and rad;
    - ``failed`` (N,) bool, the samples without rates (along the path: refused or failed;
      closed loop: from the stop on);
    - ``outcome`` (N,) int8, each sample's outcome code, an index of
      :data:`singav.experiments.simulate.OUTCOMES` (tracked, halted, refused, failed; closed
      loop: tracked before the stop, the run's outcome from it on); optional in
      :func:`load_runs` (files written before it: tracked where the rates are, else failed).

    :func:`load_runs` fills the along-path ``q`` and ``factors`` from the reference, so every
    run has every key of :data:`RUN_KEYS`.
    """
    s = res.summary
    sc = res.scenario or scenarios.get(s["scenario"]["name"])
    arm = sc.arm()
    tw = sc.trajectory().twist
    data: dict[str, Any] = {"t": res.t, "q_ref": res.Q_ref, "factors_ref": res.K_ref}
    J = None
    for name, r in res.path_runs.items():
        if J is None:
            J = np.array([arm.jacobian(q) for q in res.Q_ref])
        e = np.einsum("nij,nj->ni", J, np.nan_to_num(r.QD)) - tw
        lin, ang = np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)
        lin[r.no_rates], ang[r.no_rates] = np.nan, np.nan
        _put(data, "along_path", name, None, r.QD, None,
             _damping_of(s, name, res.K_ref), lin, ang, r.no_rates)
        data[f"along_path/{name}/outcome"] = _path_codes(r)
    for name, r in res.loop_runs.items():
        K = np.full((len(r.t), res.K_ref.shape[1]), np.nan)
        if r.n_ok:
            K[:r.n_ok] = measures(arm, r.Q[:r.n_ok])
        failed = np.zeros(len(r.t), bool)
        failed[r.n_ok:] = True
        _put(data, "closed_loop", name, r.Q, r.QD, K, _damping_of(s, name, K), r.pos_err,
             r.ori_err, failed)
        codes = np.zeros(len(r.t), np.int8)
        codes[r.n_ok:] = OUTCOMES.index(r.outcome)
        data[f"closed_loop/{name}/outcome"] = codes
    meta = {"scenario": s["scenario"]["name"], "robot": s["robot"], "damping": s["damping"],
            "closed_loop_settings": s["closed_loop_settings"],
            "along_path": list(res.path_runs), "closed_loop": list(res.loop_runs),
            "keys": list(RUN_KEYS)}
    data["meta"] = np.array(json.dumps(meta))
    np.savez_compressed(path, **data)
    return Path(path)


def _path_codes(r: PathRun) -> NDArray[np.int8]:
    """The outcome code of each sample of a path run (:data:`~singav.experiments.simulate.
    OUTCOMES`).
    """
    if r.outcome is not None:
        return r.outcome
    return np.where(r.failed, OUTCOMES.index("failed"), 0).astype(np.int8)


def _put(data, mode, name, q, qd, K, lam, lin, ang, failed) -> None:
    for key, v in zip(RUN_KEYS, (q, qd, K, lam, lin, ang, failed), strict=True):
        if v is not None:
            data[f"{mode}/{name}/{key}"] = np.asarray(v)


class StoredRuns(NamedTuple):
    """``runs.npz`` loaded back: ``t`` (N,) s, ``q_ref`` (N, 6) rad, ``factors_ref`` (N, 3),
    ``meta`` (dict) and ``runs[mode][solver][key]`` (arrays, keys :data:`RUN_KEYS` and
    ``outcome``).
    """

    t: Array
    q_ref: Array
    factors_ref: Array
    meta: dict[str, Any]
    runs: dict[str, dict[str, dict[str, np.ndarray]]]


def load_runs(path: str | Path) -> StoredRuns:
    """Load a ``runs.npz`` written by ``singav reproduce`` / ``singav compare``
    (:func:`write_runs`).

    The file is checked before anything is loaded: a zip of ``.npy`` arrays whose
    uncompressed size fits in memory (a crafted file cannot make it allocate more), read
    without pickles; then its ``meta`` and every run's arrays (shapes (N,), (N, n)).

    Raises:
        ValueError: if ``path`` is not such a file, naming what is wrong.
    """
    path = Path(path)
    where = f"path {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"path must be an existing runs.npz file, got {str(path)!r}")
    _check_archive(path, where)
    try:
        with np.load(path, allow_pickle=False) as z:
            files = set(z.files)
            if not {"t", "q_ref", "factors_ref", "meta"} <= files:
                raise ValueError(f"{where} is not a runs.npz of singav (keys missing)")
            meta = _meta(z["meta"], where)
            t = _array(z, "t", where, ndim=1)
            n = len(t)
            q_ref = _array(z, "q_ref", where, rows=n)
            f_ref = _array(z, "factors_ref", where, rows=n)
            runs: dict[str, dict[str, dict[str, np.ndarray]]] = {}
            for mode in ("along_path", "closed_loop"):
                shared = {"q": q_ref, "factors": f_ref} if mode == "along_path" else {}
                for name in meta[mode]:
                    missing = [k for k in RUN_KEYS if k not in shared
                               and f"{mode}/{name}/{k}" not in files]
                    if missing:
                        raise ValueError(f"{where}: {mode}/{name} lacks {missing}")
                    run = {k: shared[k] if k in shared else _array(z, f"{mode}/{name}/{k}",
                                                                   where, rows=n)
                           for k in RUN_KEYS}
                    key = f"{mode}/{name}/outcome"  # absent in archives before the outcomes
                    run["outcome"] = (_array(z, key, where, ndim=1, rows=n) if key in files
                                      else np.where(run["failed"], OUTCOMES.index("failed"), 0)
                                      .astype(np.int8))
                    runs.setdefault(mode, {})[name] = run
            return StoredRuns(t, q_ref, f_ref, meta, runs)
    except (OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{where} cannot be read as a runs.npz: {exc}") from None


def _check_archive(path: Path, where: str) -> None:
    """Refuse anything but a zip of ``.npy`` members whose uncompressed size fits in memory."""
    try:
        with zipfile.ZipFile(path) as zf:
            members = zf.infolist()
    except (OSError, zipfile.BadZipFile, EOFError, ValueError) as exc:
        raise ValueError(f"{where} is not a runs.npz (not a zip archive: {exc})") from None
    if len(members) > MAX_MEMBERS or any(not m.filename.endswith(".npy") for m in members):
        raise ValueError(f"{where} is not a runs.npz (members other than .npy arrays)")
    check_allocation(float(sum(m.file_size for m in members)),
                     f"{where} (uncompressed {sum(m.file_size for m in members)} bytes)",
                     "it is not a runs.npz singav wrote on this machine")


def _meta(raw: np.ndarray, where: str) -> dict[str, Any]:
    """The ``meta`` record: a JSON object with the lists of solver names per mode."""
    try:
        meta = json.loads(str(raw))
    except (ValueError, RecursionError):
        raise ValueError(f"{where}: its meta is not JSON") from None
    ok = isinstance(meta, dict) and all(
        isinstance(meta.get(mode), list) and all(isinstance(n, str) for n in meta[mode])
        for mode in ("along_path", "closed_loop"))
    if not ok:
        raise ValueError(f"{where}: its meta lacks the solver lists of along_path and "
                         "closed_loop")
    return meta


def _array(z: Any, key: str, where: str, *, ndim: int | None = None,
           rows: int | None = None) -> np.ndarray:
    """Array ``key`` of the archive: numeric (or boolean), 1-D or 2-D, with ``rows`` rows."""
    try:
        a = z[key]
    except ValueError as exc:  # e.g. an object array (pickles are refused)
        raise ValueError(f"{where}: {key} cannot be read: {exc}") from None
    if a.dtype.kind not in "biuf" or a.ndim not in (1, 2) or (ndim and a.ndim != ndim) or (
            rows is not None and a.shape[0] != rows):
        raise ValueError(f"{where}: {key} has dtype {a.dtype} and shape {a.shape}, not a "
                         "series of the run's samples")
    return a


def wrist_peaks(stored: StoredRuns, names=("sep-exact", "direct", "sep-dr", "sep-edr"),
                ) -> dict[str, Any]:
    """Peak |q̇4|, |q̇6| (rad/s) along the path of each solver in ``names``, their ratio to the
    path's nominal rate (its largest angular speed |ω|, rad/s), and for the damped solvers the
    largest share of their derived bound ``rate_bound()`` over every sample (≤ 1: within it).
    ``stored``: :func:`load_runs` of a run (the along-path runs and the damping preset used).
    """
    sc = scenarios.get(stored.meta["scenario"])
    arm = sc.arm()
    tw = sc.trajectory().twist
    nominal = float(np.linalg.norm(tw[:, 3:], axis=1).max())
    runs = stored.runs.get("along_path", {})
    out: dict[str, Any] = {"nominal_rate_rad_s": nominal,
                           "nominal_rate": "largest angular speed |w| of the path's twist"}
    bound_solvers = build_solvers(arm, [n for n in names if n in runs and n in ("sep-dr",
                                  "sep-edr", "sep-dr-dir", "sep-edr-dir")],
                                  params=stored.meta["damping"]["preset"])
    for n in names:
        if n not in runs:
            continue
        qd = runs[n]["qd"]
        p4, p6 = float(np.nanmax(np.abs(qd[:, 3]))), float(np.nanmax(np.abs(qd[:, 5])))
        row = {"peak_qd4_rad_s": p4, "peak_qd6_rad_s": p6, "peak_qd4_over_nominal": p4 / nominal,
               "peak_qd6_over_nominal": p6 / nominal}
        if n in bound_solvers:
            B = np.array([bound_solvers[n].rate_bound(x) for x in tw])
            share = np.divide(np.abs(qd), B, out=np.zeros_like(B), where=B > 0)
            row["max_share_of_rate_bound"] = float(np.nanmax(share))
            row["within_rate_bound"] = bool(np.all(np.abs(qd) <= B))
        out[n] = row
    return out
