"""Random joint configurations of the positioning mechanism, the input of the vectorized
benches (``bench_fit.py``, ``bench_drives.py``)."""

from __future__ import annotations

import numpy as np

from app.core.tracked.mechanism import JOINT_NAMES, Mechanism, joint_limits


def random_joints(mech: Mechanism, n: int, seed: int = 0) -> np.ndarray:
    """``n`` configurations (rows in ``JOINT_NAMES`` order) drawn within the joint limits,
    each rear ring set behind its front ring by a spread the mechanism allows (so that the
    rows are configurations it can take, not just any point of the box of limits)."""
    rng = np.random.default_rng(seed)
    lim = joint_limits(mech)
    q = np.column_stack([rng.uniform(*lim[name], n) for name in JOINT_NAMES])
    for f, r in ((0, 1), (3, 4)):
        q[:, r] = q[:, f] - rng.uniform(mech.spread_min, mech.spread_max, n)
    return q
