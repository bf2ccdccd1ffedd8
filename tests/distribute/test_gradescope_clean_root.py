"""setup.sh and run_autograder in a clean Debian root, as Gradescope runs them.

Two roots made by ``debootstrap --variant=minbase`` of the host's release:
**no Python at all** (the zip of ``python -m autograder.distribute.gradescope.build``
set up by ``setup.sh``, then a full-marks and a broken submission graded into
/autograder/results/results.json) and **Debian's python3.11 without venv**
(``setup.sh --plan`` only). Each root lives in a tmpfs of its own mount
namespace, so nothing is left mounted when its processes end
(``mounts_under`` checks). Roots are kept as tars in build/clean-root/.
Needs root, Linux, debootstrap, unshare, pivot_root, the Debian mirror and
PyPI: mandatory when CI=true, skipped with a reason elsewhere.
Design notes (cost, mounts): docs/internals.md, section tests/distribute/test_gradescope_clean_root.py.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.grader.cases import POINTS
from autograder.grader.written import written_text
from conftest import require
from test_gradescope import reference_py

REPO = Path(__file__).resolve().parents[2]
CACHE = REPO / "build" / "clean-root"
TIMEOUT = 1800            # a hang guard only: setup.sh prints its steps' times
TMPFS_SIZE = "3g"         # the root with its venv is about 1 GB
# What a Gradescope image has in its environment: nothing of the host's, but
# for the network's: its DNS (resolv.conf) and, where the host's pip trusts a
# CA bundle of its own (a TLS-inspecting proxy, as on the machine this was
# written on), that bundle, given to pip as PIP_CERT.
ROOT_ENV = {"PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
            "HOME": "/root", "LANG": "C.UTF-8"}
HOST_CA = "/etc/kin-host-ca.pem"

# sh, run in the new namespaces: $1 the empty folder to mount the root on,
# $2 the root's tar, $3 the autograder.zip, $4 the test's folder (bound at
# /kin-test: submissions in, results out), $5 the host's CA bundle or "",
# then `env -i NAME=VALUE... bash -c SCRIPT`.
GRADESCOPE_IN_A_FRESH_ROOT = r'''
set -eu
r="$1"; tar="$2"; zip="$3"; io="$4"; ca="$5"; shift 5
mount --make-rprivate /
mount -t tmpfs -o size=$KIN_TMPFS_SIZE,mode=755 clean-root "$r"
tar -C "$r" -xf "$tar"
"$KIN_UNZIP" "$zip" "$r/autograder/source"
mkdir -p "$r/autograder/submission" "$r/autograder/results" "$r/kin-test"
cp /etc/resolv.conf "$r/etc/resolv.conf"
[ -z "$ca" ] || cp "$ca" "$r/etc/kin-host-ca.pem"
mount -t proc proc "$r/proc"
mount --rbind /dev "$r/dev"
mount --bind "$io" "$r/kin-test"
mkdir "$r/.host" && cd "$r" && pivot_root . .host
umount -l /.host && rmdir /.host    # the root's own umount from here on
exec /usr/bin/env -i "$@"
'''

# bash, run in the root: setup.sh as Gradescope runs it, then each folder of
# /kin-test/submissions graded as Gradescope does, its results.json and
# run_autograder's output kept in /kin-test/out.
SETUP_AND_GRADE = r'''
set -euo pipefail
cd /autograder/source
start=$SECONDS
state() { find /var/lib/apt /var/cache/apt /var/lib/dpkg /autograder/source -printf '%p %s %T@\n' 2>/dev/null | sort | sha256sum; }
state > /kin-test/out/state-before
bash ./setup.sh $SETUP_ARGS > /kin-test/out/setup.log 2>&1 || { tail -50 /kin-test/out/setup.log; exit 1; }
echo "setup.sh: $((SECONDS - start)) s" >> /kin-test/out/setup.log
state > /kin-test/out/state-after
[ -n "$SETUP_ARGS" ] && exit 0
{ command -v python3.11 bwrap; readlink -f .venv/bin/python; .venv/bin/python -m pip list --format=freeze; } \
  > /kin-test/out/installed.txt
cp /autograder/source/run_autograder /autograder/run_autograder
for submission in /kin-test/submissions/*/; do
  name="$(basename "$submission")"
  rm -rf /autograder/submission/* /autograder/results/*
  cp -r "$submission". /autograder/submission/
  start=$SECONDS
  (cd /autograder && ./run_autograder) > "/kin-test/out/$name.log" 2>&1 || { cat "/kin-test/out/$name.log"; exit 1; }
  echo "run_autograder: $((SECONDS - start)) s" >> "/kin-test/out/$name.log"
  cp /autograder/results/results.json "/kin-test/out/$name.json"
done
'''


def host_release() -> tuple[str, str | None]:
    """(codename, Debian mirror URL) of the host, from os-release and apt's sources."""
    release = dict(line.split("=", 1) for line in Path("/etc/os-release").read_text().splitlines()
                   if "=" in line)
    codename = release.get("VERSION_CODENAME", "").strip('"')
    sources = [Path("/etc/apt/sources.list"), *sorted(Path("/etc/apt/sources.list.d").glob("*"))]
    text = "\n".join(p.read_text(errors="replace") for p in sources
                     if p.is_file() and p.suffix in (".list", ".sources"))
    mirrors = (re.findall(r"^URIs:\s*(\S+)", text, re.M)
               + re.findall(r"^deb\s+(?:\[[^]]*\]\s+)?(\S+)", text, re.M))
    return codename, next((m for m in mirrors if m.rstrip("/").endswith("/debian")), None)


def host_ca_bundle() -> Path | None:
    """The CA bundle the host's pip uses, if it names one (PIP_CERT or pip's config)."""
    named = os.environ.get("PIP_CERT")
    if not named:
        done = subprocess.run([sys.executable, "-m", "pip", "config", "get", "global.cert"],
                              capture_output=True, text=True)
        named = done.stdout.strip() if done.returncode == 0 else ""
    return Path(named) if named and Path(named).is_file() else None


def mounts_under(folder: Path) -> list[str]:
    """Mount points at or under ``folder`` in this process's mount namespace."""
    folder = str(folder.resolve())
    points = [line.split()[4] for line in Path("/proc/self/mountinfo").read_text().splitlines()]
    return [p for p in points if p == folder or p.startswith(folder + "/")]


def in_fresh_root(tar: Path, zip_path: Path, work: Path, script: str, env: dict) -> subprocess.CompletedProcess:
    """Run bash ``script`` as root in a fresh copy of the root in ``tar``, in RAM, with
    the zip in /autograder/source and ``work`` at /kin-test; only ROOT_ENV and ``env``."""
    mount_point = work / "root"
    mount_point.mkdir()
    ca = host_ca_bundle()
    variables = {**ROOT_ENV, **env, **({"PIP_CERT": HOST_CA} if ca else {})}
    unzip = [sys.executable, "-c",
             "import os, sys, zipfile\n"
             "with zipfile.ZipFile(sys.argv[1]) as z:\n"
             "    for i in z.infolist():\n"
             "        z.extract(i, sys.argv[2]); os.chmod(os.path.join(sys.argv[2], i.filename), i.external_attr >> 16 & 0o777)"]
    unzip_script = work / "unzip"
    unzip_script.write_text("#!/bin/sh\nexec " + " ".join(f"'{part}'" for part in unzip) + ' "$@"\n')
    unzip_script.chmod(0o755)
    command = ["unshare", "--mount", "--pid", "--fork", "--kill-child", "--",
               "sh", "-c", GRADESCOPE_IN_A_FRESH_ROOT, "sh",
               str(mount_point), str(tar), str(zip_path), str(work), str(ca or ""),
               *[f"{key}={value}" for key, value in variables.items()], "/bin/bash", "-c", script]
    host_env = dict(os.environ, KIN_TMPFS_SIZE=TMPFS_SIZE, KIN_UNZIP=str(unzip_script))
    try:
        return subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT, env=host_env)
    finally:
        assert not mounts_under(mount_point), f"a mount under {mount_point} outlived its namespace"
        mount_point.rmdir()        # empty: the root was in the namespace's tmpfs


@pytest.fixture(scope="module")
def release():
    require(sys.platform == "linux" and os.geteuid() == 0,
            "a Debian root is built and entered as root on Linux")
    require(all(shutil.which(tool) for tool in ("debootstrap", "unshare", "pivot_root", "mount")),
            "debootstrap, unshare, pivot_root and mount are needed (.ci/system-packages.sh "
            "installs debootstrap)")
    codename, mirror = host_release()
    require(bool(codename) and mirror is not None,
            "the host's Debian release and mirror are not in /etc/os-release and /etc/apt/sources*")
    return codename, mirror


def cached_root(name: str, make) -> Path:
    """``CACHE/NAME.tar``: made once, by ``make(tar)`` writing the tar."""
    tar = CACHE / f"{name}.tar"
    if not tar.is_file():
        CACHE.mkdir(parents=True, exist_ok=True)
        partial = CACHE / f"{name}.tar.partial"
        make(partial)
        os.replace(partial, tar)
    return tar


EMPTY_APT_LISTS = "rm -rf /var/lib/apt/lists && mkdir -p /var/lib/apt/lists/partial"   # as images ship


@pytest.fixture(scope="module")
def minbase_tar(release, tmp_path_factory):
    codename, mirror = release

    def debootstrap(tar: Path):
        folder = tmp_path_factory.mktemp("debootstrap") / codename
        # in namespaces of its own too: the /proc (and, in a container, /dev) it mounts
        # in the target go with it, even if it is killed half-way
        done = subprocess.run(["unshare", "--mount", "--pid", "--fork", "--kill-child", "--",
                               "debootstrap", "--variant=minbase", codename, str(folder), mirror],
                              capture_output=True, text=True, timeout=TIMEOUT)
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        assert not mounts_under(folder), f"debootstrap left mounts under {folder}"
        subprocess.run(["sh", "-c", EMPTY_APT_LISTS.replace("/var", f"{folder}/var")], check=True)
        subprocess.run(["tar", "-C", str(folder), "-cf", str(tar), "."], check=True)
        shutil.rmtree(folder)

    return cached_root(f"{codename}-minbase", debootstrap)


@pytest.fixture(scope="module")
def python_tar(minbase_tar, release, zip_path, tmp_path_factory):
    """The minbase root with Debian's python3.11, and not python3.11-venv."""
    def add_python(tar: Path):
        work = tmp_path_factory.mktemp("add-python")
        done = in_fresh_root(minbase_tar, zip_path, work, f"""set -e
            apt-get update -qq
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3.11 >/dev/null
            {EMPTY_APT_LISTS}
            rm -rf /autograder {HOST_CA}
            tar -C / --one-file-system --exclude=./kin-test -cf /kin-test/root.tar .""", {})
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        shutil.move(work / "root.tar", tar)

    return cached_root(f"{release[0]}-minbase-python3.11", add_python)


@pytest.fixture(scope="module")
def zip_path(gradescope_zip):
    return gradescope_zip


def gradescope(tar: Path, zip_path: Path, work: Path, submissions: dict[str, dict[str, str]],
               setup_args: str = "") -> dict:
    """setup.sh (with ``setup_args``) in a fresh root from ``tar``, then each of
    ``submissions`` ({name: {path: text}}) graded: {"setup": log, name: (results, log)}."""
    for name, files in submissions.items():
        for path, text in files.items():
            (work / "submissions" / name / path).parent.mkdir(parents=True, exist_ok=True)
            (work / "submissions" / name / path).write_text(text, encoding="utf-8")
    (work / "submissions").mkdir(exist_ok=True)
    (work / "out").mkdir()
    started, load = time.monotonic(), os.getloadavg()[0]
    done = in_fresh_root(tar, zip_path, work, SETUP_AND_GRADE, {"SETUP_ARGS": setup_args})
    print(f"\n{tar.name}: {time.monotonic() - started:.0f} s wall, load {load:.1f} -> {os.getloadavg()[0]:.1f}")
    setup_log = (work / "out" / "setup.log").read_text() if (work / "out" / "setup.log").exists() else ""
    print("\n".join(line for line in setup_log.splitlines() if line.startswith(("setup", "setup.sh"))))
    assert done.returncode == 0, (done.stdout + done.stderr)[-5000:]
    installed = work / "out" / "installed.txt"
    graded = {"setup": setup_log, "installed": installed.read_text() if installed.exists() else "",
              "state unchanged": (work / "out" / "state-before").read_text()
                                 == (work / "out" / "state-after").read_text()}
    for name in submissions:
        log = (work / "out" / f"{name}.log").read_text()
        print(log.splitlines()[-1])
        graded[name] = json.loads((work / "out" / f"{name}.json").read_text()), log
    return graded


def broken_line_search() -> str:
    text = reference_py()
    broken = text.replace("if f(proj_z(z + sigma * dz)) < energy:", "if f(proj_z(z + sigma * dz)) <= energy:")
    assert broken != text
    return broken


@pytest.fixture(scope="module")
def no_python(minbase_tar, zip_path, tmp_path_factory):
    """The root with no Python: setup.sh, a full-marks and a broken submission."""
    return gradescope(minbase_tar, zip_path, tmp_path_factory.mktemp("no-python"), {
        "full-marks": {"kinematics.py": reference_py()},
        "broken": {"answers/kinematics.py": broken_line_search()}})


def by_function(results: dict) -> dict[str, tuple[float, float]]:
    """{function: (score, max_score)} summed over its tests."""
    sums = {}
    for test in results["tests"]:
        name = test["name"].split("/")[0]
        score, most = sums.get(name, (0.0, 0.0))
        sums[name] = (score + test["score"], most + test["max_score"])
    return sums


def test_setup_installs_python_and_bubblewrap_where_there_is_no_python(no_python):
    log = no_python["setup"]
    assert "setup: Python 3.11 from the image's archive (python3.11, python3.11-venv)" in log
    assert "setup: apt-get install python3.11 python3.11-venv bubblewrap (" in log
    assert "setup: autograder ready: /autograder/source/kinlib/__init__.py" in log
    # bubblewrap works in a fresh root entered as a container is
    assert "setup: submissions run in bubblewrap" in log
    lines = no_python["installed"].splitlines()
    assert lines[:3] == ["/usr/bin/python3.11", "/usr/bin/bwrap", "/usr/bin/python3.11"]
    installed = {line.split("==")[0].lower().replace("_", "-") for line in lines[3:]}
    assert {"numpy", "scipy", "casadi", "matplotlib", "nbformat", "meshio", "ipywidgets", "pythreejs"} <= installed
    assert not installed & {"jupyterlab", "voila", "nbgrader", "jupyter-server", "notebook"}


def test_full_marks_in_the_clean_root(no_python):
    results, log = no_python["full-marks"]
    assert results["score"] == 100 and results["max_score"] == 100, \
        [t["name"] for t in results["tests"] if t["score"] < t["max_score"]]
    assert by_function(results) == {name: (pytest.approx(points, abs=1e-4),) * 2
                                    for name, points in POINTS.items()}
    lines = results["output"].splitlines()
    assert lines[0] == f"automatic 100 / 100; {written_text(None)}"   # the zip has no notebooks
    for name, points in POINTS.items():
        assert any(re.fullmatch(rf"\s*{name}\s+{points:g} / {points:g}", line) for line in lines), name
    assert "submissions run in bubblewrap" in results["output"]
    assert "grading 1 file(s): kinematics.py" in log and "score 100.0 / 100" in log


def test_a_broken_line_search_loses_only_its_points_in_the_clean_root(no_python):
    results, log = no_python["broken"]
    sums = by_function(results)
    lost = {name for name, (score, most) in sums.items() if score < most - 1e-9}
    assert lost == {"line_search"}
    assert 100 - POINTS["line_search"] < results["score"] < 100
    assert results["score"] == pytest.approx(100 - POINTS["line_search"] + sums["line_search"][0], abs=1e-4)
    line = next(line for line in results["output"].splitlines() if line.strip().startswith("line_search"))
    assert re.fullmatch(rf"\s*line_search\s+(\S+) / {POINTS['line_search']:g}", line)
    assert float(line.split()[1]) == pytest.approx(sums["line_search"][0], abs=0.01)
    assert "grading 1 file(s): answers/kinematics.py" in log


def test_setup_keeps_the_images_python_311_and_adds_its_venv_module(python_tar, zip_path, tmp_path):
    graded = gradescope(python_tar, zip_path, tmp_path, {}, setup_args="--plan")
    log = graded["setup"]
    assert re.search(r"setup: Python 3\.11 from the image \(Python 3\.11\.\d+\), its venv module "
                     r"from the archive \(python3\.11-venv\)", log)
    assert "setup: would apt-get install python3.11 python3.11-venv bubblewrap, then pip install" in log
    assert graded["state unchanged"], "setup.sh --plan changed apt's or the source's files"
    assert "(package lists in a temporary folder)" in log
