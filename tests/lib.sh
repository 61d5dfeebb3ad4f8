# Shared by the shell tests: a private temporary folder, the pass/fail
# tally and the bad-input check. Source it after setting -uo pipefail.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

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
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}
