"""The robot compiled for computation: a floor of its own, below kinematics and dynamics.

* :mod:`.layout`: the one :class:`~.layout.Layout` per robot, its one cache, and the
  constants of forward kinematics;
* :mod:`.packing`: the kernels' packed model (one float and one int buffer, every array
  a view), the index tree, the composite-body constants, the single-state checks;
* :mod:`.kernels`: the numba loops (``cache=True``, strict IEEE) and their one joint-pose
  step (:mod:`.kernels.common`);
* :mod:`.single_state`: one plain state (B = 1) by one compiled call: D, the frame
  Jacobian, C(q, q̇);
* :mod:`.threads`: a batch split over threads for the ``nogil`` kernels;
* :mod:`.numba_switch`: ``MTR_DYN_NO_NUMBA``, read at each call.

Why a floor and not ``dynamics/fast/`` (where ``architecture.md`` puts it): forward
kinematics needs the layout's constants and the geometric Jacobian at B = 1 runs the
compiled single-state entry, and kinematics sits below dynamics. Nothing here is a new
formula: each kernel names the formula module it arranges, and imports only
:mod:`mtr_dyn.model`. The dispatch between these kernels and the numpy path, and the
numpy groups, stay in :mod:`mtr_dyn.dynamics.fast`.
"""
