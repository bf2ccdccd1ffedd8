#!/usr/bin/env bash
# Debian packages the tests use: bubblewrap (the grader's sandbox),
# chromium (the browser tests in tests/browser, driven by Playwright) and
# debootstrap (tests/distribute/test_gradescope_clean_root.py builds a clean Debian root).
# Installed only where we are root and apt-get exists (a fresh CI machine);
# elsewhere the tests that need them skip with a reason (and fail under CI=true).
set -euo pipefail
needed=()
command -v bwrap >/dev/null 2>&1 || needed+=(bubblewrap)
[ -x "${KINLIB_CHROMIUM:-/usr/bin/chromium}" ] || needed+=(chromium)
command -v debootstrap >/dev/null 2>&1 || needed+=(debootstrap)
[ ${#needed[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian packages: ${needed[*]}"
  apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${needed[@]}" >/dev/null
else
  echo "note: not installing ${needed[*]} (needs root and apt-get); tests that need them will skip"
fi
