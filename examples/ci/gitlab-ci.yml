# GitLab CI: do the dynamics engines still agree on our robot, and did anything move
# since the references were frozen? Paste into .gitlab-ci.yml and change
# robots/my_robot.urdf and refs/ to your own paths. Freeze the references once, and
# commit refs/:
#   mtr-dyn references update --urdf robots/my_robot.urdf --dir refs/
mtr-dyn:
  image: python:3.11
  stage: test
  timeout: 20 minutes
  rules:
    - changes: ["robots/**/*", "refs/**/*", ".gitlab-ci.yml"]
  before_script:
    # Until mtr_dyn is on PyPI, install it from its repository instead:
    #   pip install "mtr_dyn[engines] @ git+https://github.com/OWNER/mtr_dyn" pytest
    - pip install "mtr_dyn[engines]" pytest
  script:
    # One JUnit test case per robot x quantity x pair, plus one per reference file:
    # GitLab shows them in the merge request's test report. A failing item fails the job.
    - pytest --mtr-dyn-urdf robots/my_robot.urdf --mtr-dyn-references refs/ --junitxml=mtr-dyn.xml
  after_script:
    # after_script runs even when the script failed: the summary table says what
    # disagreed (kept as an artifact; `--format junit` writes the check as JUnit XML).
    - mtr-dyn check --urdf robots/my_robot.urdf --format markdown > mtr-dyn.md
  artifacts:
    when: always
    paths: [mtr-dyn.md, mtr-dyn.xml]
    reports:
      junit: mtr-dyn.xml
