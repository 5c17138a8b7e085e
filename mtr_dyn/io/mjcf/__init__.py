"""Our MJCF reader, read the way MuJoCo's compiler reads the file: :mod:`.reader` (the body
tree into a :class:`~mtr_dyn.model.robot.Robot`), :mod:`.defaults` (``<include>`` and
``<default>`` classes), :mod:`.frames` (numbers, ``<compiler>``, orientations),
:mod:`.inertia` (inertials, and geoms' mass and inertia), :mod:`.schema` (which attributes
each element may carry), :mod:`.sections` (what around the tree is read, ignored or
refused), and :mod:`.standard_models` (the models gymnasium and dm_control ship).
"""

from mtr_dyn.io.mjcf.reader import load_mjcf, robot_from_mjcf_text

__all__ = ["load_mjcf", "robot_from_mjcf_text"]
