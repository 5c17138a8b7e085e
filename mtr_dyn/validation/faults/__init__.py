"""Fault injection: the textbook mistakes, each a wrapped implementation of ours handed to the
check."""
