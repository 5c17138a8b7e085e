"""numba kernels (``cache=True``, strict IEEE: no ``fastmath``), imported only when numba is
installed and switched on. ``literal`` is the reference (the lecture's sum over bodies);
the others are the live paths. ``common`` holds what they share (the one joint-pose step,
forward kinematics, com Jacobian columns, world inertias); the states-innermost composite
loop keeps its own pose step (its docstring says why).
"""
