"""The mujoco engine: its adapter in mtr_dyn's layout, and what it reads and computes."""
