# GitHub Actions: do the dynamics engines still agree on our robot, and did anything
# move since the references were frozen? Copy to .github/workflows/mtr-dyn.yml and
# change robots/my_robot.urdf and refs/ to your own paths.
# Freeze the references once, and commit refs/:
#   mtr-dyn references update --urdf robots/my_robot.urdf --dir refs/
name: mtr-dyn

on:
  push:
    paths: ["robots/**", "refs/**", ".github/workflows/mtr-dyn.yml"]
  pull_request:
    paths: ["robots/**", "refs/**", ".github/workflows/mtr-dyn.yml"]
  workflow_dispatch:

permissions:
  contents: read

jobs:
  dynamics:
    runs-on: ubuntu-latest
    timeout-minutes: 20
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install mtr_dyn with the engines
        # Until mtr_dyn is on PyPI, install it from its repository instead:
        #   pip install "mtr_dyn[engines] @ git+https://github.com/OWNER/mtr_dyn" pytest
        run: pip install "mtr_dyn[engines]" pytest
      - name: Engines agree (annotations on the URDF lines)
        run: mtr-dyn check --urdf robots/my_robot.urdf --format github
      - name: Job summary
        # Runs even when the check failed, so the table shows what disagreed.
        if: ${{ !cancelled() }}
        run: mtr-dyn check --urdf robots/my_robot.urdf --format markdown >> "$GITHUB_STEP_SUMMARY"
      - name: Frozen references unchanged (one pytest item per robot x quantity x pair)
        if: ${{ !cancelled() }}
        run: >-
          pytest --mtr-dyn-urdf robots/my_robot.urdf --mtr-dyn-references refs/
          --junitxml=mtr-dyn.xml
      - name: Upload the JUnit XML
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v4
        with:
          name: mtr-dyn-junit
          path: mtr-dyn.xml
