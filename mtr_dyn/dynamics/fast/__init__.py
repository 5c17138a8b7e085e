"""The same formulas arranged for speed: the compiled layout of a robot, the dispatch
between the numpy path and the compiled kernels, the numpy groups, the single-state
entries, the batched SPD solve and the thread split. Nothing here is a new formula: each
module names the formula module it arranges.
"""
