# ssaoval's accuracy gate in GitLab CI (reports/README.md, "CI examples"): on
# a merge request against its target branch, on any other branch's pipeline
# against the default branch. The judge is that branch's: its ssaoval, gate
# file, baseline and every file they name; the change supplies only the
# renderer that draws the sweep.
ssao-accuracy:
  image: debian:12
  rules:
    - if: $CI_PIPELINE_SOURCE == "merge_request_event"
      variables: {BASE: $CI_MERGE_REQUEST_TARGET_BRANCH_NAME}
    - if: $CI_COMMIT_BRANCH && $CI_COMMIT_BRANCH != $CI_DEFAULT_BRANCH
      variables: {BASE: $CI_DEFAULT_BRANCH}
  variables: {GIT_DEPTH: 0}
  before_script:
    # debian:12 has no git, which the base branch's checkout needs.
    - apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates
  script:
    - git fetch origin "$BASE"
    - git worktree add base FETCH_HEAD
    - bash scripts/setup.sh runtime && bash scripts/build.sh ssaoval
    - cd base && bash scripts/build.sh ssaoval && cd ..
    - build/ssaoval sweep base/gates/ci-sweep.json -o sweep-out
    - base/build/ssaoval gate base/gates/ci.json sweep-out --baseline base/gates/baseline --junit gate.xml
  artifacts:
    when: always
    reports: {junit: gate.xml}
    paths: [gate.xml, sweep-out/gate/]
