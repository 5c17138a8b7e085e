"""The standard robots of the derivative cross-checks, as ours and as the three engine
adapters (Pinocchio, MuJoCo, Drake), with sampled states and the six derivative blocks
of an adapter: shared by the adapter-derivative tests and ours-against-the-adapters."""

from __future__ import annotations

import functools

import numpy as np

#: Two exact derivatives (Pinocchio analytical, Drake AutoDiff) of one model: measured
#: ≤ 1.5e-12 here (solo12's ∂q̈/∂q, conditioning of M; tiago_pro 5e-12); 1e-10 as in the
#: other cross-checks.
EXACT_RTOL = 1e-10
#: panda (9 dof, fixed, mimic finger as a dof), ur5 (fixed), solo12 (floating) and
#: talos (floating, 38 dof, SRDF armature).
ROBOTS = ("panda", "ur5", "solo12", "talos")


@functools.cache
def robots_and_adapters(name: str) -> dict:
    """Ours and the three adapters of a standard robot, in our joint order."""
    from mtr_dyn.engines.drake.adapter import load_drake
    from mtr_dyn.engines.mujoco.adapter import load_mujoco
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio
    from mtr_dyn.validation.sources import load_source_model, standard_sources

    src = standard_sources([name])[0]
    ours = load_source_model(src)
    srdf = src.srdf_path if src.use_srdf_armature else None
    kw = {"floating_base": src.floating_base, "srdf_path": srdf, "joint_names": ours.joint_names}
    return {
        "ours": ours,
        "pinocchio": load_pinocchio(src.urdf_path, **kw),
        "mujoco": load_mujoco(src.urdf_path, **kw),
        "drake": load_drake(src.urdf_path, **kw),
    }


@functools.cache
def sampled_states(name: str, n: int = 2):  # noqa: ANN201
    """(q, v, a, tau), n states of ``name`` (sample_states, seed 7; tau normal)."""
    from mtr_dyn.validation.sampling import sample_states

    ours = robots_and_adapters(name)["ours"]
    q, v, a = sample_states(ours, n, 7)
    tau = np.random.default_rng(7).normal(size=v.shape)
    return q, v, a, tau


def adapter_derivatives(e, q, v, a, tau) -> dict[str, np.ndarray]:  # noqa: ANN001
    """The six derivative blocks of an engine adapter ``e`` at one state."""
    dtau = e.inverse_dynamics_derivatives(q, v, a)
    dqdd = e.forward_dynamics_derivatives(q, v, tau)
    return {
        "dg_dq": e.gravity_derivatives(q),
        "dtau_dq": dtau[0],
        "dtau_dv": dtau[1],
        "dqdd_dq": dqdd[0],
        "dqdd_dv": dqdd[1],
        "dqdd_dtau": dqdd[2],
    }
