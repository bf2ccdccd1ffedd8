#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image:
# the zip is unpacked in /autograder/source (this script's folder).
#
# 1. apt: bubblewrap (the grader's sandbox; where it is missing or does not
#    work in the container, every submission is refused, not graded, unless
#    the zip was built with --unsandboxed: then it is graded with resource
#    limits only and results.json says so to the student; the last step
#    below says which it will be) and, unless the image has a Python 3.11 with venv,
#    python3.11 + python3.11-venv from the image's archive (Debian bookworm,
#    Ubuntu 22.04), else from the deadsnakes PPA on Ubuntu (24.04 has no
#    3.11; this branch needs Launchpad and is the one not tested here).
#    One apt-get install, no upgrade, no recommends, no compilers: every
#    Python package comes as a wheel.
# 2. a venv at $KIN_VENV (default: .venv beside this script) with
#    requirements.txt (exported from the project's uv.lock: exact versions with
#    their hashes, the project's dependencies less the Jupyter servers),
#    --require-hashes --no-deps, wheels only: nothing is resolved on the day,
#    so the image grades with the versions the tests ran with. The project itself
#    is not pip-installed: run_autograder puts this folder first on
#    PYTHONPATH, so kinlib and autograder are the zip's, with their rigs.
#
# Each step prints its time. `setup.sh --plan` changes nothing on the machine:
# it reads fresh package lists into a temporary folder (never apt's own), says
# which Python it would use and what it would install, and removes the folder.
# tests/distribute/test_gradescope_clean_root.py runs this in fresh debootstrap'd Debian
# roots, with and without Python 3.11.
set -euo pipefail
plan_only=false
usage="usage: setup.sh [--plan]   (Gradescope runs it once, as root, in /autograder/source;
       --plan: say which Python and which packages it would install, and change nothing)"
case "${1:-}" in
  --plan) plan_only=true ;;
  -h|--help) echo "$usage"; exit 0 ;;
  "") ;;
  *) echo "$usage" >&2; exit 2 ;;
esac
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${KIN_VENV:-$SOURCE/.venv}"
export DEBIAN_FRONTEND=noninteractive
last=$SECONDS
took() { echo "setup: $1 ($((SECONDS - last)) s)"; last=$SECONDS; }

# --plan: apt reads and writes its package lists and caches in a folder of
# its own, removed on exit, so the machine's apt state stays as it was.
apt_options=()
if $plan_only; then
  plan_state="$(mktemp -d "${TMPDIR:-/tmp}/kin-setup-plan.XXXXXX")"
  trap 'rm -rf "$plan_state"' EXIT
  mkdir -p "$plan_state/lists/partial" "$plan_state/cache/archives/partial"
  apt_options=(-o "Dir::State::Lists=$plan_state/lists" -o "Dir::Cache=$plan_state/cache"
               -o "Dir::State::status=/var/lib/dpkg/status" -o "Debug::NoLocking=1"
               -o "APT::Sandbox::User=root")
fi
apt_install() { apt-get install -y -qq --no-install-recommends "$@" >/dev/null; }
in_archive() { [ -n "$(apt-cache "${apt_options[@]}" policy "$1" 2>/dev/null | sed -n 's/^ *Candidate: *//p' | grep -v '(none)')" ]; }
python_ok() { command -v python3.11 >/dev/null && python3.11 -c 'import ensurepip, venv' 2>/dev/null; }

apt-get "${apt_options[@]}" update -qq >/dev/null
took "apt-get update${plan_state:+ (package lists in a temporary folder)}"
packages=()
if python_ok; then
  echo "setup: Python 3.11 from the image: $(command -v python3.11) ($(python3.11 -V 2>&1))"
elif in_archive python3.11-venv; then
  if command -v python3.11 >/dev/null; then
    echo "setup: Python 3.11 from the image ($(python3.11 -V 2>&1)), its venv module from the archive (python3.11-venv)"
  else
    echo "setup: Python 3.11 from the image's archive (python3.11, python3.11-venv)"
  fi
  packages+=(python3.11 python3.11-venv)
elif grep -qs '^ID=ubuntu' /etc/os-release; then
  echo "setup: python3.11 is not in this image's archive: from the deadsnakes PPA"
  if ! $plan_only; then
    apt_install software-properties-common gpg-agent
    add-apt-repository -y ppa:deadsnakes/ppa >/dev/null
    apt-get update -qq >/dev/null
    took "adding the deadsnakes PPA"
  fi
  packages+=(python3.11 python3.11-venv)
else
  echo "setup: no Python 3.11 here and none in this image's archive ($(. /etc/os-release && echo "$PRETTY_NAME")):" \
       "use a Debian bookworm or Ubuntu 22.04/24.04 base image" >&2
  exit 1
fi
if in_archive bubblewrap; then
  packages+=(bubblewrap)
else
  echo "setup: bubblewrap is not in this image's archive: submissions will not be graded unless the zip was built with --unsandboxed (resource limits only)"
fi
if $plan_only; then
  echo "setup: would apt-get install ${packages[*]:-(nothing)}, then pip install -r requirements.txt in $VENV"
  exit 0
fi
if [ ${#packages[@]} -gt 0 ]; then
  apt_install "${packages[@]}"
fi
python_ok || { echo "setup: python3.11 with venv is still missing after apt-get install" >&2; exit 1; }
took "apt-get install ${packages[*]:-(nothing)}"

python3.11 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --only-binary=:all: \
  --require-hashes --no-deps -r "$SOURCE/requirements.txt"
"$VENV/bin/python" -m pip check
took "venv and pip install -r requirements.txt"

cd "$SOURCE"
# sandbox.txt: written by build.py --unsandboxed (run_autograder reads it too)
if [ "$(cat "$SOURCE/sandbox.txt" 2>/dev/null)" = "limits-only" ]; then export KIN_SANDBOX=limits-only; fi
# Not fatal when bubblewrap is refused here: the image may be built with other
# privileges than it runs with; run_autograder refuses each submission then.
PYTHONPATH="$SOURCE" "$VENV/bin/python" -c "import autograder.grader.grade, kinlib
from autograder.grader import runner
print('setup: autograder ready:', kinlib.__file__)
try:
    print('setup:', runner.sandbox_description())
except runner.SandboxUnavailable as error:
    print('setup: WARNING: submissions will NOT be graded in this image:', error)"
took "check"
