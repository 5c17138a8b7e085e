"""Two small MJCF models worked by hand (gravity −9.81 z, no geoms: explicit inertials).

* ``PENDULUM``: body ``link`` on hinge ``swing`` about y at the world origin, its com
  ``L`` below the pivot, armature ``ARM``: ``M = m L² + Iyy + ARM``, and with the com at
  ``R_y(θ)(0, 0, −L) = (−L sin θ, 0, −L cos θ)``, ``V = −m g L cos θ`` and
  ``g(θ) = ∂V/∂θ = m g L sin θ``.
* ``CART``: body ``cart`` with two joints in one body, slide ``x`` along x then hinge
  ``th`` about y (MuJoCo applies them in file order: translate, then turn about the
  moved origin), com ``L`` below: ``c = (x − L sin θ, 0, −L cos θ)``, so
  ``M = [[m, −m L cos θ], [−m L cos θ, m L² + Iyy]]`` in the order (x, th).
"""

from __future__ import annotations

import numpy as np

M, L, IYY, ARM, G = 1.5, 0.4, 0.02, 0.1, 9.81
#: Principal moments of the link (Ixx, Iyy, Izz), triangle inequality kept.
DIAG = (0.03, IYY, 0.025)

PENDULUM = f"""<mujoco model="pendulum">
  <compiler angle="radian"/>
  <option gravity="0 0 -{G}"/>
  <worldbody>
    <body name="link">
      <joint name="swing" type="hinge" axis="0 1 0" armature="{ARM}"/>
      <inertial pos="0 0 -{L}" mass="{M}" diaginertia="{DIAG[0]} {DIAG[1]} {DIAG[2]}"/>
    </body>
  </worldbody>
</mujoco>
"""

CART = f"""<mujoco model="cart">
  <compiler angle="radian"/>
  <option gravity="0 0 -{G}"/>
  <worldbody>
    <body name="cart">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="th" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -{L}" mass="{M}" diaginertia="{DIAG[0]} {DIAG[1]} {DIAG[2]}"/>
    </body>
  </worldbody>
</mujoco>
"""


def write(tmp_path, text: str, name: str) -> str:  # noqa: ANN001
    path = tmp_path / f"{name}.xml"
    path.write_text(text)
    return str(path)


def pendulum_mass_matrix() -> np.ndarray:
    return np.array([[M * L**2 + IYY + ARM]])


def pendulum_gravity(theta: float) -> np.ndarray:
    return np.array([M * G * L * np.sin(theta)])


def cart_mass_matrix(theta: float) -> np.ndarray:
    """In the order (x, th)."""
    c = -M * L * np.cos(theta)
    return np.array([[M, c], [c, M * L**2 + IYY]])
