"""The maps between mtr_dyn's coordinate layout and each engine's (see :mod:`.common`)."""
