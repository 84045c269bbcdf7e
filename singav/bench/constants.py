"""Constants of ``singav bench``: arms, the timed solver, batch sizes, memory per row."""

from singav.arms.puma.robots import DH_ROBOTS

#: The arms timed side by side by default: the shipped DH robots, the Jaco2 (a PUMA-pattern
#: URDF arm) and the UR5 (the UR family, singav's extension).
ARMS = (*DH_ROBOTS, "jaco2", "ur5")
#: The arm every other is compared with.
REFERENCE = "paper6r"
SEP = "sep-edr"
BATCH_N = (10**3, 10**4, 10**5, 10**6)
#: bytes per configuration of ``joint_velocity`` on (N, 6): q and twist in (2 x 48), rates out
#: (48); the per-row diagnostics go to a 48-byte scratch, not an N-row array.
BYTES_JOINT_VELOCITY = 3 * 6 * 8
#: ... and with the diagnostics array [k1, k2, k3, λ1, λ2, λ3] per row (``solve``'s kernel).
BYTES_WITH_DIAGNOSTICS = 4 * 6 * 8

#: ``--quick``: this fraction of each solver's ``bench_calls`` (at least 30 calls).
QUICK_FRACTION = 0.02
