"""numba kernels (``cache=True``, strict IEEE: no ``fastmath``), imported only when numba is
installed and switched on. ``literal`` is the reference (the lecture's sum over bodies);
the others are the live paths.
"""
