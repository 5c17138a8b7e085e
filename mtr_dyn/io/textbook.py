"""Textbook arms of the lecture and of Spong, Hutchinson & Vidyasagar, as :class:`Robot`.

All are built from standard DH tables with :func:`mtr_dyn.dh.from_dh` (so DH frame i
is the named link ``link{i}``) except the Cartesian PP robot, built directly. Units:
m, rad, kg, kg m².
"""

from __future__ import annotations

import math

import numpy as np

from mtr_dyn.errors import ModelError
from mtr_dyn.io.dh import DHRow, from_dh
from mtr_dyn.model.inertia import box_inertia
from mtr_dyn.model.robot import Body, Frame, Joint, Robot

G = 9.81
HALF_PI = math.pi / 2


def _rod_x(mass: float, length: float, izz: float | None = None) -> np.ndarray:
    """Slender rod along x: ``I_yy = I_zz = m l²/12`` (or ``izz``), small ``I_xx``.

    ``I_xx = I_zz/100`` keeps the tensor positive definite (a rod of finite
    thickness) and inside the triangle inequality.
    """
    i = mass * length**2 / 12.0 if izz is None else izz
    return np.diag([i / 100.0, i, i])


def _positive(**values: float) -> None:
    for key, value in values.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ModelError(f"{key}={value!r}: expected a finite number > 0", file="textbook")


def planar_elbow(
    l1: float = 1.0,
    l2: float = 1.0,
    lc1: float = 0.5,
    lc2: float = 0.5,
    m1: float = 1.0,
    m2: float = 1.0,
    I1: float | None = None,
    I2: float | None = None,
    *,
    lecture_gravity: bool = True,
    g: float = G,
) -> Robot:
    """The planar elbow (2R) arm of the lecture, moving in the x-y plane.

    DH rows ``(θ_i, d=0, a=l_i, α=0)``; link i's centre of mass is ``l_ci`` from joint
    i along the link, ``I_i`` (kg m², default ``m l²/12``) its inertia about the z
    axis through the com (only ``I_zz`` enters the planar dynamics). Closed forms:
    ``J_vc1 = [[−l_c1 s1, 0], [l_c1 c1, 0]]`` (the notes drop the 1, ERRATA 5) and
    ``J_vc2 = [[−l1 s1 − l_c2 s12, −l_c2 s12], [l1 c1 + l_c2 c12, l_c2 c12]]``.

    Gravity: with ``lecture_gravity`` (default) it is ``(0, −g, 0)``, along −y of the
    plane of motion, the lecture's choice (ERRATA 6: ``P1 = m1 g l_c1 sin q1``);
    otherwise ``(0, 0, −g)``, normal to the plane, so it exerts no joint torque.
    """
    _positive(l1=l1, l2=l2, m1=m1, m2=m2)
    rows = [
        DHRow(a=l1, mass=m1, com=(lc1 - l1, 0.0, 0.0), inertia=_rod_x(m1, l1, I1)),
        DHRow(a=l2, mass=m2, com=(lc2 - l2, 0.0, 0.0), inertia=_rod_x(m2, l2, I2)),
    ]
    gravity = (0.0, -g, 0.0) if lecture_gravity else (0.0, 0.0, -g)
    return from_dh(rows, name="planar_elbow", gravity=gravity)


def cartesian_pp(m1: float = 1.0, m2: float = 1.0, *, g: float = G) -> Robot:
    """The lecture's Cartesian PP robot: q1 slides along z (vertical), q2 along y.

    Both centres of mass sit at their body origins, so the potential energy is
    ``P = g (m1 + m2) q1`` with gravity ``(0, 0, −g)``; ``D = diag(m1 + m2, m2)``.
    The point Jacobian of link 2 is ``[[0, 0], [0, 1], [1, 0]]`` (linear rows).
    Limits: q1 in [0, 1] m, q2 in [−0.5, 0.5] m.
    """
    _positive(m1=m1, m2=m2)
    eye = np.eye(4)
    bodies = (
        Body("base", 0.0, np.zeros(3), np.zeros((3, 3)), ("base",)),
        Body("link1", m1, np.zeros(3), box_inertia(m1, 0.1, 0.1, 0.1), ("link1",)),
        Body("link2", m2, np.zeros(3), box_inertia(m2, 0.1, 0.1, 0.1), ("link2",)),
    )
    joints = (
        Joint("q1", "prismatic", 0, 1, eye, np.array([0.0, 0.0, 1.0]), 0.0, 1.0),
        Joint("q2", "prismatic", 1, 2, eye, np.array([0.0, 1.0, 0.0]), -0.5, 0.5),
    )
    frames = tuple(Frame(b.name, i, eye) for i, b in enumerate(bodies))
    return Robot("cartesian_pp", bodies, joints, frames=frames, gravity=np.array([0, 0, -g]),
                 source="lecture: Cartesian PP robot")


def anthropomorphic_3r(
    a2: float = 1.0,
    a3: float = 1.0,
    d1: float = 0.0,
    masses: tuple[float, float, float] = (1.0, 1.0, 1.0),
) -> Robot:
    """The anthropomorphic (elbow) arm with Spong's DH frames (SHV Example 3.4).

    DH rows ``(θ1, d1, 0, +π/2)``, ``(θ2, 0, a2, 0)``, ``(θ3, 0, a3, 0)``; the tip o3
    (frame ``link3``) has the linear Jacobian J11 of the lecture's REMINDER 3 with
    ``det J11 = a2 a3 s3 (a2 c2 + a3 c23)`` (ERRATA 7). Links are uniform rods
    (link 1 along z0 of length d1).
    """
    _positive(a2=a2, a3=a3)
    m1, m2, m3 = masses
    rows = [
        # Frame 1 has y1 = z0, so link 1 (from o0 up to o1) lies along −y1.
        DHRow(d=d1, alpha=HALF_PI, mass=m1, com=(0.0, -d1 / 2, 0.0),
              inertia=np.diag([m1 * (d1**2 / 12 + 1e-3), m1 * 1e-3, m1 * (d1**2 / 12 + 1e-3)])),
        DHRow(a=a2, mass=m2, com=(-a2 / 2, 0.0, 0.0), inertia=_rod_x(m2, a2)),
        DHRow(a=a3, mass=m3, com=(-a3 / 2, 0.0, 0.0), inertia=_rod_x(m3, a3)),
    ]
    return from_dh(rows, name="anthropomorphic_3r")


def spherical_wrist(d6: float = 0.1, masses: tuple[float, float, float] = (0.5, 0.5, 0.2)) -> Robot:
    """Spong's spherical wrist (SHV Table 3.3): rows ``(θ4, 0, 0, −π/2)``,
    ``(θ5, 0, 0, +π/2)``, ``(θ6, d6, 0, 0)``.

    Singular when ``z3`` and ``z5`` are aligned, i.e. θ5 = 0 or π (REMINDER 2, ERRATA
    8). Here z3 is the base frame's z axis (``link0``). θ5 limits are (−π, π].
    """
    m4, m5, m6 = masses
    small = np.diag([1e-3, 1e-3, 1e-3])
    rows = [
        DHRow(alpha=-HALF_PI, mass=m4, inertia=m4 * small),
        DHRow(alpha=HALF_PI, mass=m5, inertia=m5 * small),
        DHRow(d=d6, mass=m6, com=(0.0, 0.0, -d6 / 2), inertia=m6 * small),
    ]
    return from_dh(rows, name="spherical_wrist")


def stanford_arm(d2: float = 0.154, d6: float = 0.263) -> Robot:
    """The Stanford arm (SHV Table 3.4): RRP arm with a spherical wrist.

    Rows ``(θ1, 0, 0, −π/2)``, ``(θ2, d2, 0, +π/2)``, ``(0, d3*, 0, 0)`` (prismatic,
    d3 in [0.2, 1.0] m), ``(θ4, 0, 0, −π/2)``, ``(θ5, 0, 0, +π/2)``, ``(θ6, d6, 0, 0)``.
    Default d2, d6 are Paul's Stanford-arm lengths (m); the masses and inertias are
    illustrative (simple boxes), not published data.
    """
    box = box_inertia
    rows = [
        DHRow(alpha=-HALF_PI, mass=9.0, inertia=box(9.0, 0.2, 0.2, 0.3)),
        DHRow(d=d2, alpha=HALF_PI, mass=6.0, inertia=box(6.0, 0.2, 0.2, 0.2)),
        DHRow(kind="prismatic", mass=4.0, com=(0.0, 0.0, -0.3), inertia=box(4.0, 0.1, 0.1, 0.6),
              limits=(0.2, 1.0)),
        DHRow(alpha=-HALF_PI, mass=1.0, inertia=box(1.0, 0.08, 0.08, 0.08)),
        DHRow(alpha=HALF_PI, mass=0.6, inertia=box(0.6, 0.06, 0.06, 0.06)),
        DHRow(d=d6, mass=0.5, com=(0.0, 0.0, -0.05), inertia=box(0.5, 0.05, 0.05, 0.1)),
    ]
    return from_dh(rows, name="stanford_arm")


# Puma 560 dynamic parameters (Armstrong, Khatib & Burdick 1986, as tabulated in the
# Robotics Toolbox for MATLAB, P. Corke, model `mdl_puma560`): standard DH, com in
# frame i, diagonal inertia about the com in frame i axes.
PUMA_MASSES = (0.0, 17.4, 4.8, 0.82, 0.34, 0.09)
PUMA_COMS = (
    (0.0, 0.0, 0.0),
    (-0.3638, 0.006, 0.2275),
    (-0.0203, -0.0141, 0.070),
    (0.0, 0.019, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 0.032),
)
PUMA_INERTIAS = (
    (0.0, 0.35, 0.0),
    (0.13, 0.524, 0.539),
    (0.066, 0.086, 0.0125),
    (1.8e-3, 1.3e-3, 1.8e-3),
    (0.3e-3, 0.4e-3, 0.3e-3),
    (0.15e-3, 0.15e-3, 0.04e-3),
)
PUMA_LIMITS_DEG = ((-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266))
PUMA_MOTOR_INERTIA = (200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6)
PUMA_GEAR_RATIO = (-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686)


def puma560(*, motor_inertia: bool = False, physical_link1: bool = False) -> Robot:
    """Unimation Puma 560, standard DH with Armstrong's dynamic parameters.

    Source: B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and
    inertial parameters of the PUMA 560 arm", ICRA 1986, as tabulated in P. Corke's
    Robotics Toolbox (``mdl_puma560``). DH: a2 = 0.4318, a3 = 0.0203, d3 = 0.15005,
    d4 = 0.4318, α = [π/2, 0, −π/2, π/2, −π/2, 0] (m, rad).

    Args:
        motor_inertia: add the reflected motor inertia ``Jm G²`` as armature.
        physical_link1: the published link-1 inertia ``diag(0, 0.35, 0)`` violates the
            triangle inequality (only I_yy, about z0, matters: link 1 turns about z0
            only); with this flag use ``diag(0.175, 0.35, 0.175)`` instead, which gives
            the same dynamics and is a valid rigid-body tensor (MuJoCo requires one).
    """
    geometry = (
        (0.0, 0.0, HALF_PI),
        (0.0, 0.4318, 0.0),
        (0.15005, 0.0203, -HALF_PI),
        (0.4318, 0.0, HALF_PI),
        (0.0, 0.0, -HALF_PI),
        (0.0, 0.0, 0.0),
    )
    rows = []
    for i, (d, a, alpha) in enumerate(geometry):
        inertia = np.diag(PUMA_INERTIAS[i])
        if i == 0 and physical_link1:
            inertia = np.diag([0.175, 0.35, 0.175])
        lo, hi = PUMA_LIMITS_DEG[i]
        rows.append(
            DHRow(d=d, a=a, alpha=alpha, mass=PUMA_MASSES[i], com=PUMA_COMS[i], inertia=inertia,
                  limits=(math.radians(lo), math.radians(hi)))
        )
    armature = None
    if motor_inertia:
        armature = [jm * gr**2 for jm, gr in zip(PUMA_MOTOR_INERTIA, PUMA_GEAR_RATIO, strict=True)]
    robot = from_dh(rows, name="puma560", armature=armature)
    return robot.replace(source="Armstrong, Khatib & Burdick 1986 via Corke mdl_puma560")


def textbook_arms() -> dict[str, Robot]:
    """Every textbook arm with its default parameters, by name."""
    return {
        "planar_elbow": planar_elbow(),
        "cartesian_pp": cartesian_pp(),
        "anthropomorphic_3r": anthropomorphic_3r(),
        "spherical_wrist": spherical_wrist(),
        "stanford_arm": stanford_arm(),
        "puma560": puma560(),
    }
