"""The input side: where robot models come from.

* :mod:`~mtr_dyn.io.urdf` (with :mod:`~mtr_dyn.io.urdf_elements`): our URDF reader.
* :mod:`~mtr_dyn.io.dh`: Denavit-Hartenberg tables to models, and models to URDF.
* :mod:`~mtr_dyn.io.textbook`: the lecture's arms as DH tables.
* :mod:`~mtr_dyn.io.registry`: the standard robots of example-robot-data.

Readers depend on the model layer only (numpy, defusedxml); no engine is imported.
"""
