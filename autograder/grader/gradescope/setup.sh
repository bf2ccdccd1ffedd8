#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image:
# the zip is unpacked in /autograder/source (this script's folder).
#
# It installs Python 3.11 (the project requires >=3.11,<3.12; from Ubuntu's
# archive, or the deadsnakes PPA where the archive has none), makes a venv at
# $KIN_VENV (default: .venv beside this script) with the project installed
# from this folder, and installs bubblewrap for the grader's sandbox when apt
# has it (without it the grader falls back to resource limits only, and says
# so in every results.json).
set -euo pipefail
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${KIN_VENV:-$SOURCE/.venv}"
export DEBIAN_FRONTEND=noninteractive

apt_install() { apt-get install -y -qq --no-install-recommends "$@" >/dev/null; }

apt-get update -qq >/dev/null
if ! { command -v python3.11 >/dev/null && python3.11 -c 'import ensurepip, venv' 2>/dev/null; }; then
  if ! apt_install python3.11 python3.11-venv; then
    echo "python3.11 is not in this image's archive: adding the deadsnakes PPA"
    apt_install software-properties-common gpg-agent
    add-apt-repository -y ppa:deadsnakes/ppa >/dev/null
    apt-get update -qq >/dev/null
    apt_install python3.11 python3.11-venv
  fi
fi
if apt_install bubblewrap; then
  echo "bubblewrap installed: $(bwrap --version)"
else
  echo "bubblewrap is not available here: the grader will run with resource limits only"
fi

python3.11 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
# Editable, so that kinlib finds its rigs in $SOURCE/data (run_autograder also
# puts $SOURCE first on PYTHONPATH).
"$VENV/bin/python" -m pip install --quiet -e "$SOURCE"
"$VENV/bin/python" -c "import autograder.grader.grade, kinlib; print('autograder ready:', kinlib.__file__)"
