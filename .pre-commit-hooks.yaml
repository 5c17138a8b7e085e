# pre-commit hook definitions of mtr_dyn (https://pre-commit.com). In a project's
# .pre-commit-config.yaml:
#   - repo: https://github.com/OWNER/mtr_dyn   # until mtr_dyn is published
#     rev: v0.1.0
#     hooks:
#       - id: mtr-dyn-check
- id: mtr-dyn-check
  name: mtr-dyn check (the engines agree on the URDF)
  description: >-
    Cross-checks mtr_dyn against Pinocchio, MuJoCo, Drake and iDynTree on each changed
    URDF (3 states each); fails naming the file, the body and the quantity.
  # pre-commit appends the changed files; mtr-dyn-precommit puts --urdf before each.
  entry: mtr-dyn-precommit
  language: python
  files: \.urdf$
  # Each file is its own robot: one process for all of them imports the engines once.
  require_serial: true
  # The reference engines, pinned as pyproject.toml's "engines" extra pins them
  # (tests/cli/test_ci_examples.py checks that the two lists match).
  additional_dependencies:
    - pin==4.1.0
    - mujoco==4.0.1
    - example-robot-data-loaders==5.0.0
    - drake==1.51.1
    - idyntree==15.1.0
