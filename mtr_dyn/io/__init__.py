"""The input side: where robot models come from.

* :mod:`~mtr_dyn.io.urdf` (with :mod:`~mtr_dyn.io.urdf_elements`): our URDF reader.
* :mod:`~mtr_dyn.io.dh`: Denavit-Hartenberg tables to models, and models to URDF.
* :mod:`~mtr_dyn.io.textbook`: the lecture's arms as DH tables.
* :mod:`~mtr_dyn.io.registry`: the standard robots of example-robot-data (and how
  each loader changes the model: the "as loaded" rows).
* :mod:`~mtr_dyn.io.mjcf` (with ``mjcf_defaults``, ``mjcf_frames``, ``mjcf_inertia``,
  ``mjcf_schema``): our MJCF reader; :mod:`~mtr_dyn.io.mjcf_models`: the MJCF models
  of gymnasium and dm_control.

Readers depend on the model layer only (numpy, defusedxml); no engine is imported.
"""
