"""``mtr_dyn.compare(a, b)``: model against model, as ``mtr-dyn compare A B``.

The validation code (and an engine, with ``engine=``) is imported only when
:func:`compare` runs (``import mtr_dyn`` stays numpy-only).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mtr_dyn.model.robot import Robot
    from mtr_dyn.validation.model_comparison import ModelComparison

#: Default number of seeded states (``validation.model_compare.DEFAULT_SAMPLES``).
DEFAULT_SAMPLES = 16


def compare(
    a: str | Path | Robot,
    b: str | Path | Robot,
    *,
    joint_map: Mapping[str, str] | None = None,
    engine: str | None = None,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    rtol: float | None = None,
    package_paths: Mapping[str, str | Path] | None = None,
    floating_base: bool = False,
) -> ModelComparison:
    """Whether two models are the same robot, and what differs and how much it matters.

    Joints are matched by name (``joint_map`` {name in A: name in B} for renames). At
    ``samples`` seeded states (q within A's limits, q̇ and q̈ uniform in ±1 rad/s and
    ±1 rad/s², mapped to B's layout), every quantity of the check but the derivatives is
    computed by ours on both models: D (kg·m²), C q̇, g, b = C q̇ + g, τ = D q̈ + b (N·m
    or N), q̈ = D⁻¹(τ − b) at the shared τ = D_A q̈ + b_A (rad/s²), the world-aligned
    Jacobians of the links both have by name, K = ½ q̇ᵀ D q̇ and P = −Σ m gᵀ c (J).
    Each is compared with the check's relative error
    ``max over states of ‖x_A − x_B‖ / max(‖x_A‖, ‖x_B‖, floor)`` (Frobenius / 2-norm;
    the floor from A's scale), B's values in A's dof order. The model differences are
    named element by element (joint origin in m and rad, axis in rad, limits, damping,
    friction, armature; body mass in kg, com in m, inertia relative): see
    :func:`mtr_dyn.model.diff.model_differences`.

    Args:
        a, b: a URDF or MJCF file, a standard robot's name (``"panda"``,
            ``"panda (as loaded)"``), or a :class:`~mtr_dyn.Robot`.
        joint_map: renames, {name in A: name in B}.
        engine: also compute every quantity with this engine on both models.
        samples: number of seeded states (1 .. 100000).
        seed: the states' seed.
        rtol: one relative tolerance for every quantity and for the differences'
            significance, finite and in (0, 1); None: the check's per quantity.
        package_paths: package name -> folder for ``package://`` URIs.
        floating_base: read a URDF file with a free-flying base (an MJCF file states
            its own free joint; a standard robot has its loader's base).

    Returns:
        A :class:`~mtr_dyn.validation.model_comparison.ModelComparison`: ``exit_code`` 0
        (equivalent), 1 (different) or 2 (the joints do not match: not compared);
        ``to_json()``, ``text()``, ``markdown()``.

    Raises:
        ModelError: a missing, refused or SDF file, an unknown name in ``joint_map``, or
            ``rtol``/``samples``/``engine`` out of range, or neither a file nor a
            standard robot.
    """
    from mtr_dyn.validation.model_compare import compare_models

    return compare_models(
        a, b, joint_map=joint_map, engine=engine, samples=samples, seed=seed, rtol=rtol,
        package_paths=package_paths, floating_base=floating_base,
    )


__all__ = ["DEFAULT_SAMPLES", "compare"]
