"""The dynamics formulas arranged for speed: the dispatch between the numpy path and the
compiled kernels of :mod:`mtr_dyn.compiled` (:mod:`.dispatch`), the numpy path's groups
(:mod:`.numpy_groups`) and their plan (:mod:`.grouping`, :mod:`.numpy_plan`), the
Newton-Euler path with the tree Cholesky (:mod:`.rnea_path`) and the batched SPD solve
(:mod:`.spd_solve`). Nothing here is a new formula: each module names the formula module
it arranges.
"""
