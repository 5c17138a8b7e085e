"""How each engine adapter gets the derivatives of the dynamics (no engine imports).

An adapter's ``derivative_method`` is one of the four strings below; the report shows it
next to each engine's derivative columns (MuJoCo's are a finite-difference reference).
"""

from __future__ import annotations

#: Closed-form derivatives of the recursive algorithms (Pinocchio).
ANALYTICAL = "analytical"
#: Finite differences of the dynamics (MuJoCo's ``mjd_inverseFD``, ``mjd_transitionFD``).
FINITE_DIFFERENCES = "finite differences"
#: Forward-mode automatic differentiation, exact to rounding (Drake's ``AutoDiffXd``).
AUTOMATIC_DIFFERENTIATION = "automatic differentiation"
#: The engine has no derivatives of the dynamics (iDynTree).
NONE = "none"

METHODS = (ANALYTICAL, FINITE_DIFFERENCES, AUTOMATIC_DIFFERENTIATION, NONE)

#: Step of MuJoCo's finite differences (rad, m, rad/s, m/s for q and v), made centred by
#: the adapter. Centred error ≈ h²/6 |f‴|/|f′| (truncation) + u |f|/(h |f′|) (round-off,
#: u = 2.2e-16); joint angles enter through sin/cos, so |f‴| ~ |f| and the optimum is
#: h ≈ (3u)^(1/3) ≈ 1e-5. Measured on panda, ur5, talos (and the other CI robots): the
#: error of ∂τ/∂q and ∂g/∂q is smallest there (1e-6: 3e-10, 1e-5: 6e-11, 1e-4: 2e-9).
#: Velocity derivatives have no truncation error (τ and q̈ are quadratic in v).
MUJOCO_FD_STEP = 1e-5
#: Relative (Frobenius) error bound of MuJoCo's derivatives at MUJOCO_FD_STEP. Inverse
#: dynamics and gravity: h²/6·c3 + c0·u/h with c3 ≲ 1 (sin/cos) and c0 ≲ 100 (|τ|/|∂τ/∂v|,
#: gravity-dominated τ) gives ≲ 2e-9 (measured ≤ 2.8e-9, tiago_pro's ∂τ/∂v; panda 3.1e-10,
#: ur5 6.0e-10, talos 1.8e-10). Forward dynamics: MuJoCo's q̈ carries a relative error up
#: to u·κ(M), amplified by 1/h in the difference: u·κ(M)/h, with κ(M) up to 8e4 (talos)
#: and 7.6e6 (tiago_pro) on the CI robots, i.e. 2e-6 to 2e-4 as a worst case; measured
#: ∂q̈/∂q (∂q̈/∂v) against Pinocchio, worst of 4 states: panda 1.3e-9 (3.3e-9), ur5 3.5e-10
#: (8.0e-10), talos 1.3e-7 (5.7e-9), tiago_pro 1.1e-6 (6.6e-7): the κ bound holds for the
#: worst direction only. 1e-5 covers the measured worst with a factor 9 and stays far
#: below what a convention error gives (a dropped or transposed term: > 1e-2).
MUJOCO_FD_RTOL = 1e-5
