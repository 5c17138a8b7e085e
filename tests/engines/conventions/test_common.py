"""engines/conventions/common.py: the name permutation every layout map shares, and the
joint sizes (1 q / 1 v per joint, 4 / 3 for a ball joint, 7 / 6 for the free flyer)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mtr_dyn.engines.conventions.common import (
    BALL_NQ,
    BALL_NV,
    FREE_FLYER_NQ,
    FREE_FLYER_NV,
    ConventionError,
    JointSizes,
    index_by_name,
)


def test_index_by_name_is_the_permutation_that_finds_every_name() -> None:
    rng = np.random.default_rng(3)
    ours = [f"j{i}" for i in range(9)]
    for _ in range(20):
        theirs = [ours[i] for i in rng.permutation(len(ours))]
        idx = index_by_name(ours, theirs)
        assert [theirs[i] for i in idx] == ours
        # A permutation: every position of theirs used once.
        assert sorted(idx.tolist()) == list(range(len(ours)))


def test_index_by_name_of_a_subset_picks_only_those_names() -> None:
    idx = index_by_name(["b", "d"], ["a", "b", "c", "d"])
    assert idx.tolist() == [1, 3]
    assert index_by_name([], ["a"]).size == 0


def test_index_by_name_composes_like_permutations() -> None:
    # theirs2 = theirs1 reordered: finding ours in theirs2 is finding it in theirs1 and
    # then finding theirs1's positions in theirs2.
    ours = ["x", "y", "z", "w"]
    t1 = ["w", "x", "z", "y"]
    t2 = ["z", "y", "w", "x"]
    i1, i12 = index_by_name(ours, t1), index_by_name(t1, t2)
    assert index_by_name(ours, t2).tolist() == i12[i1].tolist()


def test_missing_name_is_a_convention_error_that_names_it() -> None:
    with pytest.raises(ConventionError, match="elbow"):
        index_by_name(["shoulder", "elbow"], ["shoulder", "wrist"])
    assert issubclass(ConventionError, ValueError)


def test_duplicate_name_in_theirs_is_refused() -> None:
    with pytest.raises(ConventionError, match="duplicate"):
        index_by_name(["a"], ["a", "b", "a"])


def test_layout_sizes_per_joint() -> None:
    assert (FREE_FLYER_NQ, FREE_FLYER_NV) == (7, 6)  # position + quaternion; twist
    assert (BALL_NQ, BALL_NV) == (4, 3)  # quaternion; angular velocity

    @dataclasses.dataclass(frozen=True)
    class Layout(JointSizes):
        joint_names: tuple[str, ...]
        ball: tuple[bool, ...] = ()

    plain = Layout(("a", "b", "c"))
    assert plain.joint_nq == [1, 1, 1] and plain.joint_nv == [1, 1, 1]
    mixed = Layout(("a", "b", "c"), (False, True, False))
    assert mixed.joint_nq == [1, 4, 1] and mixed.joint_nv == [1, 3, 1]
    with pytest.raises(ConventionError):
        _ = Layout(("a", "b"), (True,)).joint_nq
