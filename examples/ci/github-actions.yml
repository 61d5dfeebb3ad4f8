# ssaoval's accuracy gate on a pull request (reports/README.md, "CI examples").
# The judge is the base branch's: its ssaoval judges, with its gate file, its
# baseline and every file they name (the sweep file's scenes); the pull
# request supplies only what is under test, the renderer that draws the sweep.
name: ssao-accuracy
on: [pull_request]
jobs:
  gate:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      # debian:12 has no git: without it the checkout is an archive, and the
      # base branch cannot be checked out beside it.
      - run: apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
        with: {fetch-depth: 0}
      - run: git config --global --add safe.directory "$PWD" && git worktree add base "origin/$GITHUB_BASE_REF"
      - run: bash scripts/setup.sh runtime && bash scripts/build.sh ssaoval
      - run: cd base && bash scripts/build.sh ssaoval
      - run: build/ssaoval sweep base/gates/ci-sweep.json -o sweep-out
      - run: >-
          base/build/ssaoval gate base/gates/ci.json sweep-out --baseline base/gates/baseline
          --junit gate.xml --summary-md "$GITHUB_STEP_SUMMARY"
      - if: always()
        uses: actions/upload-artifact@v4
        with: {name: gate, path: "gate.xml\nsweep-out/gate/"}
