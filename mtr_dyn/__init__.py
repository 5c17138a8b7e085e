"""mtr_dyn: the robot-dynamics lecture's formulas from first principles, cross-checked.

Core formulas need only numpy; Pinocchio and MuJoCo are imported by
``mtr_dyn.engines`` and ``mtr_dyn.validation`` only when used.

Coordinates (see :mod:`mtr_dyn.model.robot`): ``q = [p, quat (x, y, z, w)]`` for a
floating base, then one coordinate per joint of ``robot.joint_names`` (continuous
joints are angles); ``v = [Rᵀ ṗ, ω]`` in the base frame, then joint rates.
"""

from mtr_dyn.check_api import CheckResult, check
from mtr_dyn.compare_api import compare
from mtr_dyn.dynamics.derivatives import (
    forward_dynamics_derivatives,
    gravity_derivatives,
    inverse_dynamics_derivative_terms,
    inverse_dynamics_derivatives,
)
from mtr_dyn.dynamics.euler_lagrange import (
    bias_forces,
    christoffel,
    coriolis_forces,
    coriolis_matrix,
    forward_dynamics,
    gravity_vector,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    mass_matrix_derivatives,
    mass_matrix_rate,
    potential_energy,
)
from mtr_dyn.dynamics.mass_matrix_hessian import (
    coriolis_force_derivatives,
    coriolis_force_velocity_derivatives,
    mass_matrix_second_derivatives,
)
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.dynamics.terms import Terms, evaluate
from mtr_dyn.errors import (
    ModelError,
    MtrDynError,
    SingularMassMatrixError,
    StateError,
    UnknownNameError,
)
from mtr_dyn.io.dh import DHRow, from_dh, to_urdf
from mtr_dyn.io.mjcf.reader import load_mjcf
from mtr_dyn.io.model_file import load_model
from mtr_dyn.io.registry import load
from mtr_dyn.io.urdf import load_urdf, robot_from_urdf_text
from mtr_dyn.kinematics.forward import com_positions, forward_kinematics, link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian, link_jacobians
from mtr_dyn.kinematics.pseudoinverse import damped_pinv, pinv, pinv_definition
from mtr_dyn.kinematics.rmrc import IKResult, solve_ik
from mtr_dyn.kinematics.singularity import (
    condition_number,
    elbow_determinant,
    manipulability,
    singular_directions,
    wrist_singular,
)
from mtr_dyn.kinematics.statics import joint_torques_from_wrench, static_recursion
from mtr_dyn.model.configuration import neutral, random_configuration
from mtr_dyn.model.inertia import (
    box_inertia,
    cylinder_inertia,
    inertia_findings,
    parallel_axis,
    rotate_inertia,
    sphere_inertia,
)
from mtr_dyn.model.reduction import lock_joints
from mtr_dyn.model.robot import Body, Finding, Frame, Joint, Mimic, Robot

__version__ = "0.1.0"


def __getattr__(name: str):
    """``mtr_dyn.references`` on first use (freeze/verify): a lazy import, so that
    ``import mtr_dyn`` stays free of the validation code and the engines."""
    if name == "references":
        import importlib

        return importlib.import_module(".references", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Body",
    "CheckResult",
    "DHRow",
    "Finding",
    "Frame",
    "IKResult",
    "Joint",
    "Mimic",
    "ModelError",
    "MtrDynError",
    "Robot",
    "SingularMassMatrixError",
    "StateError",
    "Terms",
    "UnknownNameError",
    "__version__",
    "bias_forces",
    "box_inertia",
    "check",
    "compare",
    "christoffel",
    "com_positions",
    "condition_number",
    "coriolis_force_derivatives",
    "coriolis_force_velocity_derivatives",
    "coriolis_forces",
    "coriolis_matrix",
    "cylinder_inertia",
    "damped_pinv",
    "elbow_determinant",
    "evaluate",
    "forward_dynamics",
    "forward_dynamics_derivatives",
    "forward_kinematics",
    "from_dh",
    "geometric_jacobian",
    "gravity_derivatives",
    "gravity_vector",
    "inertia_findings",
    "inverse_dynamics",
    "inverse_dynamics_derivative_terms",
    "inverse_dynamics_derivatives",
    "joint_torques_from_wrench",
    "kinetic_energy",
    "link_jacobians",
    "link_pose",
    "load",
    "load_mjcf",
    "load_model",
    "load_urdf",
    "lock_joints",
    "manipulability",
    "mass_matrix",
    "mass_matrix_derivatives",
    "mass_matrix_rate",
    "mass_matrix_second_derivatives",
    "neutral",
    "newton_euler",
    "parallel_axis",
    "pinv",
    "pinv_definition",
    "potential_energy",
    "random_configuration",
    "references",
    "robot_from_urdf_text",
    "rotate_inertia",
    "singular_directions",
    "solve_ik",
    "sphere_inertia",
    "static_recursion",
    "to_urdf",
    "wrist_singular",
]
