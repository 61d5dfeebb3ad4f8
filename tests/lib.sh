# Shared by the shell tests: a private temporary folder, the pass/fail
# tally and the bad-input check. Source it after setting -uo pipefail.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0 skipped=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
# skip WHY: a check that needs a tool scripts/setup.sh installs. Where setup
# ran, a missing tool is a broken install, and fails; SSAOVAL_ALLOW_SKIP=1
# (a machine that lacks it on purpose) counts it skipped instead, and says so.
skip() {
  if [ "${SSAOVAL_ALLOW_SKIP:-0}" = 1 ]; then
    echo "SKIP: $* (SSAOVAL_ALLOW_SKIP=1)"; skipped=$((skipped + 1))
  else
    bad "$* (scripts/setup.sh installs it; SSAOVAL_ALLOW_SKIP=1 skips this check)"
  fi
}

# expect_error NEEDLE OUT CMD...: exit 2, one line "ssaoval: ...NEEDLE...",
# and nothing left at OUT (a file or folder; "" to skip that check), not
# even a temporary file beside it.
expect_error() {
  local needle=$1 out=$2; shift 2
  local msg rc
  msg=$("$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 2 ]; then bad "$*: exit $rc, want 2 ($msg)"; return; fi
  if [ "$(printf '%s\n' "$msg" | wc -l)" -ne 1 ]; then bad "$*: error is not one line: $msg"; return; fi
  case "$msg" in ssaoval:*"$needle"*) ;; *) bad "$*: '$msg' lacks '$needle'"; return;; esac
  if [ -n "$out" ] && ls -d "$out"* "$(dirname "$out")"/.*tmp* >/dev/null 2>&1; then bad "$*: left output behind"; return; fi
  ok
}

# finish: the tally, and the exit status ctest reads.
finish() {
  echo "$pass passed, $fail failed, $skipped skipped"
  [ "$fail" -eq 0 ]
}
