# What the command-line test scripts share; sourced after they set $tmp (their scratch folder).
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect_error "what must appear in stderr" command...: must exit non-zero with that message.
expect_error() {
  local want=$1; shift
  if "$@" >"$tmp/out" 2>"$tmp/err"; then fail "succeeded: $*"; fi
  grep -qF -- "$want" "$tmp/err" || { cat "$tmp/err" >&2; fail "no '$want' in the error of: $*"; }
}
