"""Random states in our layout for a model loaded in an engine (MuJoCo's or Pinocchio's
layout of the same MJCF file): unit quaternions where the layout has them."""

from __future__ import annotations

import numpy as np

from mtr_dyn.engines.conventions import common as cv


def random_state(lay, nq: int, nv: int, seed: int):  # noqa: ANN001, ANN201
    """(q, v, a, tau) in our layout: unit quaternions for the base and every ball joint."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.2, 1.2, nq)
    k = 0
    if lay.floating:
        q[3:7] = rng.normal(size=4)
        q[3:7] /= np.linalg.norm(q[3:7])
        k = cv.FREE_FLYER_NQ
    for n in lay.joint_nq:
        if n == cv.BALL_NQ:
            q[k : k + 4] = rng.normal(size=4)
            q[k : k + 4] /= np.linalg.norm(q[k : k + 4])
        k += n
    return q, rng.normal(size=nv), rng.normal(size=nv), rng.normal(size=nv)
