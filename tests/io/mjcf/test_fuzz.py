"""Random MJCF trees against MuJoCo: every orientation form, joint type, geom type and
fromto, several joints in one body, welded bodies, <inertial> and geoms mixed.

Compared: body frames and the mass matrix built from the model alone (the test's
written-out sums) and from the core (link_pose, mass_matrix, gravity_vector), ball
joints included, at qpos0 and random qpos.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("mujoco")

from helpers.mjcf_compare import compare, compare_written_out  # noqa: E402

# float64 closed forms on both sides; the bar (measured: below 1e-14).
TOL = 1e-10

_num = st.floats(-1.0, 1.0, allow_nan=False).map(lambda x: round(x, 4))
_pos = st.tuples(_num, _num, _num)
_size = st.floats(0.02, 0.3).map(lambda x: round(x, 4))


def _vec(n: int) -> st.SearchStrategy[str]:
    return st.tuples(*[_num] * n).filter(lambda v: sum(x * x for x in v) > 0.01).map(
        lambda v: " ".join(map(str, v)))


_orientation = st.one_of(
    st.just(""),
    _vec(4).map(lambda v: f' quat="{v}"'),
    st.tuples(_vec(3), st.floats(-180, 180).map(lambda x: round(x, 3))).map(
        lambda t: f' axisangle="{t[0]} {t[1]}"'),
    st.tuples(_num, _num, _num).map(lambda v: f' euler="{v[0] * 90} {v[1] * 90} {v[2] * 90}"'),
    _vec(3).map(lambda v: f' zaxis="{v}"'),
    st.just(' xyaxes="0 1 0 -1 0.3 0.2"'),
)


@st.composite
def _geom(draw) -> str:
    kind = draw(st.sampled_from(["sphere", "capsule", "cylinder", "box", "ellipsoid"]))
    sizes = " ".join(str(draw(_size)) for _ in range(3))
    extra = draw(st.sampled_from(["", ' density="300"', ' mass="0.7"']))
    if kind != "sphere" and draw(st.booleans()):
        a, b = draw(_pos), draw(_pos)
        if sum((x - y) ** 2 for x, y in zip(a, b, strict=True)) < 0.01:
            b = (a[0] + 0.2, a[1], a[2])
        ends = " ".join(map(str, a + b))
        return f'<geom type="{kind}" size="{sizes}" fromto="{ends}"{extra}/>'
    pos = " ".join(map(str, draw(_pos)))
    return f'<geom type="{kind}" size="{sizes}" pos="{pos}"{draw(_orientation)}{extra}/>'


@st.composite
def _joint(draw, k: int) -> str:
    kind = draw(st.sampled_from(["hinge", "hinge", "slide", "ball"]))
    pos = " ".join(map(str, draw(_pos)))
    ref = f' ref="{draw(_num)}"' if kind != "ball" and draw(st.booleans()) else ""
    axis = f' axis="{draw(_vec(3))}"' if kind != "ball" else ""
    arm = f' armature="{abs(draw(_num))}"'
    return f'<joint name="j{k}" type="{kind}" pos="{pos}"{axis}{ref}{arm}/>'


@st.composite
def mjcf_text(draw) -> str:
    counter = iter(range(1000))
    joint_count = [0]

    def body(depth: int) -> str:
        n = next(counter)
        joints = [draw(_joint(next(counter))) for _ in range(draw(st.integers(0, 2)))]
        # MuJoCo refuses a rotation after a ball joint in one body: a ball goes last
        joints = "".join(j.replace('type="ball"', 'type="hinge"') if k < len(joints) - 1
                         and 'type="ball"' in j else j for k, j in enumerate(joints))
        joint_count[0] += joints.count("<joint")
        if draw(st.booleans()):
            mass = "".join(draw(st.lists(_geom(), min_size=1, max_size=3)))
        else:
            # moments from second moments s_k: they obey the triangle inequality
            sx, sy, sz = (draw(_size) for _ in range(3))
            d = f"{sy + sz} {sx + sz} {sx + sy}"
            mass = (f'<inertial mass="{draw(_size) * 10}" pos="{" ".join(map(str, draw(_pos)))}"'
                    f'{draw(_orientation)} diaginertia="{d}"/>')
        kids = "".join(body(depth + 1) for _ in range(draw(st.integers(0, 2 if depth < 2 else 0))))
        pos = " ".join(map(str, draw(_pos)))
        return f'<body name="b{n}" pos="{pos}"{draw(_orientation)}>{joints}{mass}{kids}</body>'

    world = "".join(body(0) for _ in range(draw(st.integers(1, 2))))
    seq = draw(st.sampled_from(["xyz", "zyx", "XYZ", "zXy"]))
    if joint_count[0] == 0:
        world = world.replace(">", '><joint name="extra"/>', 1)
    return f'<mujoco><compiler eulerseq="{seq}"/><worldbody>{world}</worldbody></mujoco>'


@pytest.mark.timeout(300)
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mjcf_text(), st.integers(0, 2**32 - 1))
def test_random_mjcf_matches_mujoco(text: str, seed: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.xml"
        path.write_text(text)
        errs = compare_written_out(path, np.random.default_rng(seed), samples=3)
        core = compare(path, np.random.default_rng(seed), samples=2)
    assert errs["frame"] < TOL, text
    assert errs["M"] < TOL, text
    assert max(core["frame"], core["M"], core["g"]) < TOL, text
