"""Frozen references: the values of every engine and ours for a model, written and
verified for CI."""
