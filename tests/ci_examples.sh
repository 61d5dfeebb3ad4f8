#!/usr/bin/env bash
# The CI examples (examples/ci/: README quotes them) run as their CI would:
# the project as a remote whose main branch is this checkout, and pull
# requests on it; each job's steps read from its YAML and run in order in
# a fresh clone (GitHub: each `run` its own shell, `actions/checkout`
# done as it does with fetch-depth 0; GitLab: its rules evaluated, then
# before_script and script in one shell). A request that only edits a doc
# passes; a request that makes the SSAO lighter (30% less occlusion) and
# loosens the gate's own code and file (GATE_TIME_RUN_TO_RUN, every
# relative allowance) fails all the same: the judge is the base's build,
# gate file and baseline. A pipeline on the default branch runs no job.
set -uo pipefail
root=$2
. "$(dirname "$0")/lib.sh"
command -v git > /dev/null || { skip "git is missing"; finish; exit; }
python3 -c "import yaml" 2> /dev/null || { skip "python3-yaml is missing"; finish; exit; }
export SSAOVAL_PROGRESS=0 HOME=$tmp/home CI=true
mkdir -p "$HOME"
git config --global user.email ci@example.invalid && git config --global user.name ci
git config --global init.defaultBranch main && git config --global advice.detachedHead false

# The remote: this checkout's tracked files (as they are in the tree) on main.
src=$tmp/src
mkdir -p "$src" && (cd "$root" && git ls-files -z | xargs -0 tar -cf -) | tar -xf - -C "$src"
git -C "$src" init -q && git -C "$src" add -A && git -C "$src" commit -qm base
git -C "$src" checkout -q -b docs
echo "A line a pull request adds." >> "$src/README.md"
git -C "$src" commit -qam "docs: a line"
git -C "$src" checkout -q -b worse main
sed -i 's|o_ao = 1.0 - occlusion / float(u_kernel_size);|o_ao = 1.0 - 0.7 * occlusion / float(u_kernel_size);|' "$src/ssao/shaders/ao.frag"
sed -i 's|#define GATE_TIME_RUN_TO_RUN 0.15|#define GATE_TIME_RUN_TO_RUN 1.5|' "$src/reports/gate.h"
sed -i 's|"relative": 0.05|"relative": 0.9|g' "$src/gates/ci.json"
git -C "$src" diff --stat | grep -q "3 files changed" || bad "the worse request's edits did not apply: $(git -C "$src" diff --stat)"
git -C "$src" commit -qam "ssao: lighter, and a looser gate"
git -C "$src" checkout -q main
git clone -q --bare "$src" "$tmp/origin.git"

# run_example CI FILE BRANCH SCENARIO: prints the job's outcome ("passed",
# "failed at STEP: rc N", "no job") on its last line.
run_example() {
  python3 - "$@" "$tmp" <<'PY'
import os, re, subprocess, sys, yaml
ci, path, branch, scenario, tmp = sys.argv[1:]
spec = yaml.safe_load(open(path))
work = os.path.join(tmp, f"{ci}-{scenario}")
env = dict(os.environ)
def sh(cmd, cwd):
    return subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env).returncode
def clone():
    subprocess.run(["git", "clone", "-q", os.path.join(tmp, "origin.git"), work], check=True)
    subprocess.run(["git", "-C", work, "checkout", "-q", branch], check=True)
def package_step(cmd):
    # The machine provides what the image lacks (git); the step must say it.
    assert "apt-get install" in cmd and " git" in cmd, cmd
if ci == "github":
    env.update(GITHUB_BASE_REF="main", GITHUB_STEP_SUMMARY=os.path.join(tmp, f"summary-{scenario}.md"))
    steps = spec["jobs"]["gate"]["steps"]
    for i, st in enumerate(steps):
        if "uses" in st:
            if st["uses"].startswith("actions/checkout"):
                assert str(st.get("with", {}).get("fetch-depth")) == "0", st
                clone()
            continue  # upload-artifact: the test keeps the files where they are
        if st.get("if") == "always()":
            continue
        cmd = st["run"]
        if cmd.startswith("apt-get"):
            package_step(cmd)
            continue
        rc = sh(cmd, work)
        if rc:
            print(f"failed at {cmd.split()[0]} {cmd.split()[1] if len(cmd.split()) > 1 else ''}: rc {rc}")
            sys.exit(0)
    print("passed")
else:
    job = spec["ssao-accuracy"]
    env.pop("CI_COMMIT_BRANCH", None)
    if scenario == "mr":
        env.update(CI_PIPELINE_SOURCE="merge_request_event", CI_MERGE_REQUEST_TARGET_BRANCH_NAME="main")
    else:
        env.update(CI_PIPELINE_SOURCE="push", CI_COMMIT_BRANCH=branch)
    env["CI_DEFAULT_BRANCH"] = "main"
    def value(t):
        t = t.strip()
        if t.startswith("$"):
            return env.get(t[1:], "")
        return t.strip('"')
    def holds(expr):
        for term in expr.split("&&"):
            m = re.fullmatch(r"\s*(\S+)\s*(==|!=)\s*(\S+)\s*", term)
            if m:
                a, op, b = value(m.group(1)), m.group(2), value(m.group(3))
                if (a == b) != (op == "=="):
                    return False
            elif not value(term):
                return False
        return True
    rule = next((r for r in job["rules"] if holds(r["if"])), None)
    if rule is None:
        print("no job")
        sys.exit(0)
    for k, v in {**job.get("variables", {}), **rule.get("variables", {})}.items():
        env[k] = value(str(v))
    assert env.get("GIT_DEPTH") == "0"
    clone()
    lines = [l for l in job.get("before_script", []) + job["script"]]
    for l in lines:
        if l.startswith("apt-get"):
            package_step(l)
    lines = [l for l in lines if not l.startswith("apt-get")]
    # One shell, as the runner's: a cd carries over; the first failing line stops it.
    marks = os.path.join(tmp, f"marks-{scenario}")
    script = "".join(f"echo {i} > {marks}\n{l}\n" for i, l in enumerate(lines))
    rc = sh("set -eo pipefail\n" + script, work)
    if rc:
        i = int(open(marks).read())
        print(f"failed at {lines[i].split()[0]} {lines[i].split()[1]}: rc {rc}")
    else:
        print("passed")
PY
}

out=$(run_example github "$root/examples/ci/github-actions.yml" docs docs 2>&1 | tail -1)
[ "$out" = passed ] && grep -q "ssaoval gate: pass" "$tmp/summary-docs.md" && ok || bad "GitHub, a doc's request: $out"
out=$(run_example github "$root/examples/ci/github-actions.yml" worse worse 2>&1 | tail -1)
[ "$out" = "failed at base/build/ssaoval gate: rc 1" ] && grep -q "ssaoval gate: FAIL" "$tmp/summary-worse.md" \
  && ok || bad "GitHub, a lighter SSAO with a looser gate of its own: $out"
out=$(run_example gitlab "$root/examples/ci/gitlab-ci.yml" worse mr 2>&1 | tail -1)
[ "$out" = "failed at base/build/ssaoval gate: rc 1" ] && [ -s "$tmp/gitlab-mr/gate.xml" ] \
  && ok || bad "GitLab, a merge request of the lighter SSAO: $out"
out=$(run_example gitlab "$root/examples/ci/gitlab-ci.yml" docs branch 2>&1 | tail -1)
[ "$out" = passed ] && ok || bad "GitLab, a branch pipeline of the doc's change: $out"
out=$(run_example gitlab "$root/examples/ci/gitlab-ci.yml" main default 2>&1 | tail -1)
[ "$out" = "no job" ] && ok || bad "GitLab, the default branch's pipeline: $out"
# README quotes the files as they are.
python3 - "$root" <<'PY' && ok || bad "README's CI examples are not the files in examples/ci/"
import re, sys
root = sys.argv[1]
text = open(root + "/reports/README.md").read()
blocks = re.findall(r"```yaml\n(.*?)```", text, re.S)
for f in ("github-actions.yml", "gitlab-ci.yml"):
    assert open(f"{root}/examples/ci/{f}").read() in blocks, f
PY
finish
