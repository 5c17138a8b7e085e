"""Helpers shared by the tests (strategies, tolerances, model builders, paths); no test
module imports another test module, only these."""
