"""Which links touch the ground: the criteria of paper sec V.A (sidewinding) and V.B
(sinus-lifting) as one test on a wave of joint angles, the end-link conventions, and the
phases where an equilibrium can jump. Lateral undulation keeps every link grounded. The rules
built on this test (a gait's, a lifting pattern's) are in `rules` and `lifting_patterns`."""

import numpy as np

from snake_model.gait.serpenoid import joint_phase_lag, serpenoid
from snake_model.spec import END_LINKS, GAIT_TABLE, GAITS, K_PHI, check_choice  # noqa: F401

MERGE = 1e-9  # switch phases closer than this [rad] are one switch
JUMP_STEP = 1e-7  # [rad] of phase: how far inside a piece its ends are read at an equilibrium jump


def check_gait(gait: str) -> str:
    return check_choice("gait", gait, GAITS)


def check_end_links(end_links: str) -> str:
    return check_choice("end_links", end_links, END_LINKS)


def grounded_links(
    phi: np.ndarray, direction: bool, phi_th: float, phi_ends: tuple[float, float] | None
) -> np.ndarray:
    """Grounding mask (n,) of links 1..n for the yaw angles phi (n-1,).

    Link i is grounded when |phi_{i-1}|, |phi_i| < phi_th (sec V.B), and with the direction
    test on (sidewinding, sec V.A) also phi_{i-1} < phi_i. ``phi_ends`` = (phi_0, phi_n) are the
    missing joints of the end links; None tests only the one joint an end link has (and no
    direction).
    """
    ends = (0.0, 0.0) if phi_ends is None else phi_ends
    ext = np.concatenate(([ends[0]], phi, [ends[1]]))
    front, rear = ext[:-1], ext[1:]  # phi_{i-1}, phi_i for link i
    front_ok = np.abs(front) < phi_th
    rear_ok = np.abs(rear) < phi_th
    grounded = front_ok & rear_ok
    if direction:
        grounded &= front < rear
    if phi_ends is None:
        grounded[0] = rear_ok[0]
        grounded[-1] = front_ok[-1]
    return grounded


def end_joint_angles(
    psi: float, alpha: float, T: float, n: int, end_links: str
) -> tuple[float, float] | None:
    """phi_0 and phi_n for the end links under a convention: eq 54 at i = 0 and i = n
    ('serpenoid'), zero ('zero'), or None to test only the joint an end link has ('single')."""
    ends, _, _ = serpenoid(psi, 0.0, alpha, T, n, [0, n])
    return end_angles(ends, end_links)


def end_angles(phi_ext: np.ndarray, end_links: str) -> tuple[float, float] | None:
    """(phi_0, phi_n) for the grounding criteria from the joint angles extended to i = 0 and
    i = n (phi_ext, first and last entries), under an end-link convention."""
    if check_end_links(end_links) == "single":
        return None
    if end_links == "zero":
        return (0.0, 0.0)
    return float(phi_ext[0]), float(phi_ext[-1])


def end_joint_coefficients(n: int, end_links: str) -> np.ndarray:
    """Amplitude factor of the extended joints 0..n: 1 where eq 54 applies, 0 for 'zero' ends."""
    amp = np.ones(n + 1)
    if check_end_links(end_links) == "zero":
        amp[[0, -1]] = 0.0
    return amp


def _sinusoid_roots(a: float, b: float, c: float, lo: float, hi: float) -> list[float]:
    """Sign changes of a sin(psi) + b cos(psi) + c on [lo, hi]."""
    R = np.hypot(a, b)
    if R <= abs(c) * (1.0 + 1e-12) or R == 0.0:
        return []  # never changes sign (at most touches zero)
    delta = np.arctan2(b, a)  # a sin + b cos = R sin(psi + delta)
    x0 = np.arcsin(-c / R)
    roots = []
    for base in (x0 - delta, np.pi - x0 - delta):
        k = np.ceil((lo - base) / (2 * np.pi))
        psi = base + 2 * np.pi * k
        while psi <= hi:
            roots.append(float(psi))
            psi += 2 * np.pi
    return roots


def equilibrium_jump_phases(gait: str, T: float, n: int, lo: float, hi: float) -> np.ndarray:
    """Bending phases psi in (lo, hi) where the equilibrium of a fixed mask can jump.

    The heading of link j deviates from the mean by a cos(psi - beta (j - 1/2)) (the sum of
    eq 54), which changes sign every N = n / (2T) links. When N is a whole number, the centres of
    links j, j + N, j + 2N, ... are then exactly collinear, on the body's centre line, at
    psi = beta (j - 1/2) (mod pi); when T is a whole number the centre of mass lies on that line
    at every instant. If the links of such a class carry the whole weight on one side of that
    instant (the other grounded links with p = 0), the minimum-norm pitch torques change branch
    there: a jump inside a mask piece (sinus-lifting with 'zero' or 'single' end links, T = 2,
    n = 16, at psi = 3 pi/8 + k pi/2: 20-36 % of the pitch power). The integration is split there
    too. Lateral undulation grounds every link (tau_hat = 0): nothing jumps.
    """
    half = n / (2.0 * T)  # links per half wave
    if not GAIT_TABLE[check_gait(gait)].lifts or abs(half - round(half)) > 1e-9 \
            or abs(T - round(T)) > 1e-9:
        return np.empty(0)
    beta = joint_phase_lag(T, n)
    k = np.arange(np.floor(lo / beta - 0.5), np.ceil(hi / beta - 0.5) + 1)
    psi = beta * (k + 0.5)
    return psi[(psi > lo + MERGE) & (psi < hi - MERGE)]
