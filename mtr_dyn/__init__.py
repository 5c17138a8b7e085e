"""mtr_dyn: the robot-dynamics lecture's formulas from first principles, cross-checked.

Core formulas need only numpy; Pinocchio and MuJoCo are imported by
``mtr_dyn.engines`` when used.
"""

from .errors import ModelError, MtrDynError, StateError
from .jacobian import geometric_jacobian
from .kinematics import com_positions, forward_kinematics, link_pose
from .model import Body, Finding, Frame, Joint, Mimic, Robot
from .urdf import load_urdf, robot_from_urdf_text

__version__ = "0.1.0"

__all__ = [
    "Body",
    "Finding",
    "Frame",
    "Joint",
    "Mimic",
    "ModelError",
    "MtrDynError",
    "Robot",
    "StateError",
    "__version__",
    "com_positions",
    "forward_kinematics",
    "geometric_jacobian",
    "link_pose",
    "load_urdf",
    "robot_from_urdf_text",
]
