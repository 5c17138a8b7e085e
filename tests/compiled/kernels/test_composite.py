"""The composite-bodies loop (mtr_dyn.compiled.kernels.composite), called as
``composite_inertia.compiled_batch`` calls it (``packed(robot).composite_args``).

* D equals the numpy per-body sum ``Σ_b J_bᵀ M_b J_b`` (mtr_dyn.dynamics.christoffel_tensor):
  the same mathematics with the sums exchanged, so round-off of a sum of per-body terms.
* Blocks of 32 states (with a padded tail) and the one-state loop give the same bits
  for a state wherever it falls (strict IEEE, independent lanes).
* Only pairs on one root path are written: D is zero between two branches.
* The elbow's closed form.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, elbow, elbow_terms, inertia_scale, numpy_D, states
from helpers.tolerances import CLOSED_FORM_RTOL, rel_err, sum_rtol

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import composite  # noqa: E402
from mtr_dyn.compiled.packing import packed, tree  # noqa: E402


def _D(robot, q, blocks: bool):  # noqa: ANN001, ANN202
    out = np.zeros((q.shape[0], robot.nv, robot.nv))
    k = composite
    kernel = k.composite_mass_matrix_blocks if blocks else k.composite_mass_matrix_states
    kernel(np.ascontiguousarray(q), *packed(robot).composite_args, out)
    return out


@pytest.mark.parametrize("name", CASES)
def test_D_equals_the_per_body_sum(name: str) -> None:
    """Sums exchanged (subtrees first): sum_rtol(nb) of ``M L² + Σ tr I``."""
    robot = case(name)
    q = states(robot, 3, 1)[0]
    D, ref = _D(robot, q, blocks=False), numpy_D(robot, q)
    tol, floor = sum_rtol(len(robot.bodies)), inertia_scale(robot, q)
    for s in range(3):
        assert rel_err(D[s], ref[s], floor) <= tol
        assert np.array_equal(D[s], D[s].T)


@pytest.mark.parametrize("name", ["tree", "tree_floating"])
def test_blocks_give_every_state_the_bits_of_the_one_state_loop(name: str) -> None:
    robot = case(name)
    B = composite.BLOCK + 7  # one full block and a padded tail
    q = states(robot, B, 2)[0]
    D_blocks = _D(robot, q, blocks=True)
    assert np.array_equal(D_blocks, _D(robot, q, blocks=False))
    assert np.array_equal(D_blocks[B - 1], _D(robot, q[B - 1 :], blocks=False)[0])
    ref = numpy_D(robot, q)
    floor = inertia_scale(robot, q)
    assert max(rel_err(D_blocks[s], ref[s], floor) for s in range(B)) <= sum_rtol(len(robot.bodies))


def test_D_vanishes_between_branches() -> None:
    """D_ij collects the bodies beyond both joints: none when i and j are on two branches."""
    robot = case("tree")
    q = states(robot, 2, 3)[0]
    D = _D(robot, q, blocks=False)
    tr = tree(robot)
    related = tr.moves_axis | tr.moves_axis.T  # one column on the other's root path
    assert not related.all()  # the tree has branches
    assert np.all(D[:, ~related] == 0.0)
    assert np.all(D[:, np.eye(robot.nv, dtype=bool)] > 0.0)


def test_elbow_closed_form() -> None:
    robot = elbow()
    q = states(robot, 3, 4)[0]
    D = _D(robot, q, blocks=False)
    for s in range(3):
        assert rel_err(D[s], elbow_terms(q[s], np.zeros(2))[0], 1.0) <= CLOSED_FORM_RTOL
