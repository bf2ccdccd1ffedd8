"""A class on JupyterHub, for real on 127.0.0.1: what ``course init --jupyterhub`` writes, run.

One hub for the module (``hub``): the course is what ``init_course(..., jupyterhub=True)``
makes, its ``jupyterhub/jupyterhub_config.py`` regenerated for the students' Python in a
cache (below) and loaded by a test config that only picks free ports and adds an admin
service with a token (what a TA's script would be). Two students with Unix accounts of
their own (``student_robot.make_accounts``) are created, given tokens and have their
servers spawned through the hub's REST API; the spawner runs each server as the student.
In their servers they fetch the bonus assignment and submit it through nbgrader's
``/assignments`` handlers; one saves a filled-in notebook through the contents API first
(as JupyterLab saves), the other hands in the release untouched. The instructor
releases, collects and autogrades through the formgrader service's API. The scores
equal the CLI's for the very notebooks collected. Everything is stopped in a finally.

Cost: built once per machine in ``CACHE`` (``$KIN_TEST_CACHE``): the students' Python (75 s;
keyed by the lock, kinlib and the release's pyproject) and configurable-http-proxy (``npm
ci``, keyed by its lock). Needs root,
useradd/userdel, node and npm: skipped without them, mandatory under CI=true.
"""
import hashlib
import json
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest
import yaml

import student_robot
from autograder.distribute import jupyterhub_course
from autograder.distribute.course import STUDENT_LOCK, closed_folders, init_course, make_student_python
from autograder.distribute.release import BONUS_ASSIGNMENT, STUDENT_FILES
from conftest import REPO, require

COURSE = "kinematics-workbook"
STUDENTS = ("ann", "ben")
CACHE = Path(os.environ.get("KIN_TEST_CACHE", "/var/cache/kinematics-workbook-tests"))
NOTEBOOK = "08-beyond-gradient-descent.ipynb"
WAIT = 120   # seconds at most for any one state (the hub answering, a server ready)


def _digest(*paths: Path) -> str:
    digest = hashlib.sha256()
    for path in paths:
        for file in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def _cached(name: str, key: str, build) -> Path:
    """``CACHE/NAME-KEY``, made by ``build(folder)`` the first time (a ``.complete`` mark
    says it finished; an unfinished one is made again). Older keys' folders are removed
    then (a students' Python takes about 800 MB)."""
    folder = CACHE / f"{name}-{key}"
    if not (folder / ".complete").exists():
        for old in CACHE.glob(f"{name}-*"):
            shutil.rmtree(old, ignore_errors=True)
        CACHE.mkdir(parents=True, exist_ok=True)
        os.chmod(CACHE, 0o755)
        build(folder)
        (folder / ".complete").write_text("")
    return folder


def _students_python() -> Path:
    """``bin/python`` of a students' Python as ``course init --student-python`` makes it."""
    key = _digest(STUDENT_LOCK, REPO / "kinlib", STUDENT_FILES / "pyproject.toml")
    return _cached("student-python", key, make_student_python) / "bin" / "python"


def _proxy() -> Path:
    """A folder with node_modules/ holding the pinned configurable-http-proxy."""
    def build(folder):
        shutil.copytree(jupyterhub_course.HUB_FILES / "proxy", folder)
        jupyterhub_course.install_proxy(folder)
    return _cached("proxy", _digest(jupyterhub_course.HUB_FILES / "proxy" / "package-lock.json"), build)


def _free_ports(count: int) -> list[int]:
    sockets = [socket.socket() for _ in range(count)]
    try:
        for s in sockets:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in sockets]
    finally:
        for s in sockets:
            s.close()


class Hub:
    """The running hub's address and REST calls (``token`` picks who calls)."""

    def __init__(self, url: str, process: subprocess.Popen, log: Path):
        self.url, self.process, self.log = url, process, log

    def call(self, method: str, path: str, token: str, body=None, timeout: float = 600):
        """``(status, parsed JSON or text)`` of ``METHOD url+path``."""
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.url + path, data=data, method=method,
                                         headers={"Authorization": f"token {token}",
                                                  "Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=timeout) as response:
                status, text = response.status, response.read().decode()
        except urllib.error.HTTPError as error:
            status, text = error.code, error.read().decode()
        try:
            return status, json.loads(text) if text else None
        except ValueError:
            return status, text

    def ok(self, method: str, path: str, token: str, body=None):
        status, answer = self.call(method, path, token, body)
        assert 200 <= status < 300, (method, path, status, answer, self.tail())
        return answer

    def wait_for(self, what: str, ready):
        """Poll ``ready()`` until true (at most WAIT s); fail with the hub's log if it dies."""
        deadline = time.monotonic() + WAIT
        while time.monotonic() < deadline:
            assert self.process.poll() is None, f"the hub exited while waiting for {what}:\n{self.tail()}"
            try:
                if ready():
                    return
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                pass
            time.sleep(0.2)   # a poll interval, not a wait for time to pass
        pytest.fail(f"{what}: not ready after {WAIT} s\n{self.tail()}")

    def tail(self) -> str:
        return self.log.read_text(errors="replace")[-4000:] if self.log.exists() else ""


def _processes_of(uids: set[int]) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if entry.stat().st_uid in uids:
                    pids.append(int(entry.name))
            except FileNotFoundError:
                pass
    return pids


def _stop(process: subprocess.Popen, uids: set[int]):
    """The hub stops its servers and services on SIGTERM; whatever is left of its process
    group or of the test's own accounts is killed."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    process.wait(timeout=30)
    for pid in _processes_of(uids):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


@pytest.fixture(scope="module")
def hub():
    """``(hub, course folder, {student: Unix user}, {who: token}, generated config text)``."""
    require(os.geteuid() == 0 and all(shutil.which(tool) for tool in ("useradd", "userdel")),
            "students with Unix accounts of their own need root (useradd, userdel)")
    require(bool(shutil.which("node") and shutil.which("npm")),
            "configurable-http-proxy needs node and npm")
    shared = Path(tempfile.mkdtemp(prefix="kinlib-hub-"))
    process, uids = None, set()
    try:
        os.chmod(shared, 0o755)
        require(not closed_folders(shared), f"students cannot reach {shared}")
        (shared / "home").mkdir(mode=0o755)
        python, proxy = _students_python(), _proxy()
        root, exchange = shared / "course", shared / "exchange"
        # timeout given: the one from the grader's budgets costs a minute here and is
        # tested in test_course.py
        init_course(root, COURSE, timeout=600, exchange=exchange, jupyterhub=True)
        generated = (root / "jupyterhub" / "jupyterhub_config.py").read_text()
        # The same files for the cached students' Python (course init would build it anew).
        files = jupyterhub_course.write_hub_files(root, COURSE, exchange, python)
        (files["proxy"] / "node_modules").symlink_to(proxy / "node_modules")
        users = student_robot.make_accounts(STUDENTS, shared / "home")
        uids = {pwd.getpwnam(user).pw_uid for user in users.values()}
        port, hub_port, proxy_port, formgrader_port = _free_ports(4)
        admin = os.urandom(16).hex()
        test_config = files["config"].with_name("test_config.py")
        test_config.write_text(
            f"load_subconfig({str(files['config'])!r})\n"
            f"c.JupyterHub.port = {port}\nc.JupyterHub.hub_port = {hub_port}\n"
            f"c.ConfigurableHTTPProxy.api_url = 'http://127.0.0.1:{proxy_port}'\n"
            f"c.JupyterHub.services[0]['url'] = 'http://127.0.0.1:{formgrader_port}'\n"
            # a spawn request answers at once (202) instead of after 10 s; the test waits for 'ready'
            "c.JupyterHub.tornado_settings = {'slow_spawn_timeout': 0}\n"
            f"c.JupyterHub.services.append({{'name': 'test-admin', 'api_token': {admin!r}}})\n"
            "c.JupyterHub.load_roles.append({'name': 'test-admin', 'services': ['test-admin'], "
            "'scopes': ['admin:users', 'admin:servers', 'tokens', 'list:users', 'read:users']})\n")
        log = shared / "hub.log"
        with open(log, "w") as out:
            process = subprocess.Popen([str(python.with_name("jupyterhub")), "-f", str(test_config)],
                                       cwd=files["config"].parent, stdout=out, stderr=subprocess.STDOUT,
                                       start_new_session=True,
                                       env={"PATH": os.environ["PATH"], "LANG": "C.UTF-8"})
        running = Hub(f"http://127.0.0.1:{port}", process, log)
        running.wait_for("the hub's API", lambda: running.call("GET", "/hub/api/", admin, timeout=5)[0] == 200)
        tokens = {"admin": admin}
        instructor = jupyterhub_course.instructor_name()
        for who in (instructor, *users.values()):
            if who != instructor:
                running.ok("POST", f"/hub/api/users/{who}", admin)
            tokens[who] = running.ok("POST", f"/hub/api/users/{who}/tokens", admin,
                                     {"note": "test", "expires_in": 3600})["token"]
        # the students' servers start while the formgrader service does
        _start_servers(running, {user: tokens[user] for user in users.values()})
        service = f"/services/{jupyterhub_course.formgrader_service(COURSE)}"
        running.wait_for("the formgrader service", lambda: running.call(
            "GET", f"{service}/formgrader/api/status", tokens[instructor], timeout=5)[0] == 200)
        yield running, root, users, tokens, generated
    finally:
        if process is not None:
            _stop(process, uids)
        if uids:
            left = student_robot.remove_accounts(
                [pwd.getpwuid(uid).pw_name for uid in uids])
            assert not left, f"userdel left these accounts: {left}"
        shutil.rmtree(shared, ignore_errors=True)


def _start_servers(hub, tokens: dict[str, str]):
    """Ask the hub to start each user's server through the REST API (side by side)."""
    for user, token in tokens.items():
        status, answer = hub.call("POST", f"/hub/api/users/{user}/server", token)
        assert status in (201, 202), (status, answer, hub.tail())


def _wait_for_servers(hub, tokens: dict[str, str]):
    """Wait until the hub says each user's server is ready."""
    for user, token in tokens.items():
        hub.wait_for(f"{user}'s server", lambda: hub.ok("GET", f"/hub/api/users/{user}", token)
                     ["servers"].get("", {}).get("ready"))


@pytest.fixture(scope="module")
def term(hub):
    """The bonus assignment released, fetched, (ann) filled in, submitted, collected and
    autograded, all through the hub: ``{"formgrader": {student: score}, "cli": {...}, ...}``."""
    running, root, users, tokens, _ = hub
    instructor = jupyterhub_course.instructor_name()
    formgrader = f"/services/{jupyterhub_course.formgrader_service(COURSE)}/formgrader/api"
    ta = tokens[instructor]
    for student, user in users.items():
        running.ok("PUT", f"{formgrader}/student/{user}", ta, {"first_name": student.title(),
                                                                "last_name": "Robot", "email": None})
    released = running.ok("POST", f"{formgrader}/assignment/{BONUS_ASSIGNMENT}/release", ta)
    assert released["success"], released
    _wait_for_servers(running, {user: tokens[user] for user in users.values()})
    owners = {}
    for student, user in users.items():
        server = f"/user/{user}"
        action = {"course_id": COURSE, "assignment_id": BONUS_ASSIGNMENT}
        running.ok("POST", f"{server}/assignments/fetch", tokens[user], action)
        path = f"{server}/api/contents/{BONUS_ASSIGNMENT}/{NOTEBOOK}"
        fetched = running.ok("GET", path, tokens[user])
        owners[student] = pwd.getpwuid((Path(pwd.getpwnam(user).pw_dir) / BONUS_ASSIGNMENT / NOTEBOOK)
                                       .stat().st_uid).pw_name
        if student == "ann":   # fills in both bonus answers and saves, as JupyterLab would
            with tempfile.TemporaryDirectory() as scratch:
                local = Path(scratch) / NOTEBOOK
                nbformat.write(nbformat.from_dict(fetched["content"]), local)
                student_robot.fill_in(local, student_robot.correct_answers())
                content = json.loads(local.read_text())
            running.ok("PUT", path, tokens[user], {"type": "notebook", "format": "json",
                                                    "content": content})
        submitted = running.ok("POST", f"{server}/assignments/submit", tokens[user], action)
        assert not isinstance(submitted, dict) or submitted.get("success", True), submitted
    collected = running.ok("POST", f"{formgrader}/assignment/{BONUS_ASSIGNMENT}/collect", ta)
    assert collected["success"], collected
    submitted = {student: root / "submitted" / user / BONUS_ASSIGNMENT for student, user in users.items()}
    with ThreadPoolExecutor(max_workers=1) as pool:   # the CLI grades while the formgrader does
        cli = pool.submit(_cli_bonus, submitted, root.parent / "cli")
        for user in users.values():
            graded = running.ok("POST", f"{formgrader}/submission/{BONUS_ASSIGNMENT}/{user}/autograde", ta)
            assert graded["success"], graded
        listed = running.ok("GET", f"{formgrader}/submissions/{BONUS_ASSIGNMENT}", ta)
        scores = {student: next(s["score"] for s in listed if s["student"] == user)
                  for student, user in users.items()}
        return {"formgrader": scores, "cli": cli.result(), "submitted": submitted, "owners": owners,
                "users": users}


def _cli_bonus(submitted: dict, out: Path) -> dict:
    """``{student: bonus points}`` from ``python -m autograder grade`` on the collected folders."""
    staged = out.parent / "cli-submissions"
    for student, folder in submitted.items():
        shutil.copytree(folder, staged / student)
    done = subprocess.run([sys.executable, "-m", "autograder", "grade",
                           *(str(staged / s) for s in submitted), "--out", str(out), "--workers", "2"],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return {s: json.loads((out / s / "results.json").read_text())["extra_data"]["bonus"]["score"]
            for s in submitted}


def test_both_submissions_are_collected_and_each_in_its_students_name(term):
    assert all((folder / NOTEBOOK).is_file() for folder in term["submitted"].values()), term["submitted"]
    # the spawner ran each server as the student: what they fetched is theirs
    assert term["owners"] == term["users"]


def test_the_formgraders_autograde_gives_the_clis_scores_for_the_same_notebooks(term):
    assert term["formgrader"] == pytest.approx(term["cli"]), term
    assert term["cli"]["ann"] > 0 and term["cli"]["ben"] == 0   # a filled-in and a blank bonus


def test_the_generated_config_binds_localhost_and_spawns_from_the_students_python(hub):
    _, root, _, _, generated = hub
    assert 'c.JupyterHub.ip = \'127.0.0.1\'' in generated and 'c.Spawner.ip = "127.0.0.1"' in generated
    assert "jupyterhub.spawner.LocalProcessSpawner" in generated
    # course init without --student-python names the suggested one (README says how to make it)
    assert "STUDENT_BIN = '/opt/kinematics-workbook/python/bin'" in generated
    assert "On JupyterHub" in (root / "README.md").read_text()


def test_a_student_cannot_open_the_formgrader(hub):
    running, _, users, tokens, _ = hub
    status, _ = running.call("GET", f"/services/{jupyterhub_course.formgrader_service(COURSE)}"
                                    "/formgrader/api/status", tokens[users["ann"]], timeout=30)
    assert status in (302, 403), status


# ---- cheap, everywhere: the files themselves -----------------------------------------

def test_the_kubernetes_values_are_yaml_with_what_zero_to_jupyterhub_needs(tmp_path):
    files = jupyterhub_course.write_kubernetes_files(tmp_path, COURSE)
    values = yaml.safe_load(files["values"].read_text())
    assert jupyterhub_course.check_z2jh_values(values, COURSE) == []
    assert "UNTESTED ON A CLUSTER" in files["values"].read_text()
    # what the chart's schema refuses is caught, so the check can fail: a key it does not
    # know under hub (it allows no other), a role without the service's name
    assert jupyterhub_course.check_z2jh_values({**values, "hub": {**values["hub"], "loadGroups": {}}},
                                               COURSE) == ["z2jh-values.yaml: hub.loadGroups is not a key "
                                                           "of the chart's hub"]
    del values["hub"]["loadRoles"][jupyterhub_course.formgrader_service(COURSE)]
    assert any("names the service" in p for p in jupyterhub_course.check_z2jh_values(values, COURSE))


def test_the_image_recipe_installs_exactly_the_students_lock(tmp_path):
    image = jupyterhub_course.write_kubernetes_files(tmp_path, COURSE)["image"]
    assert "pip install --require-hashes --no-deps -r requirements.txt" in (image / "postBuild").read_text()
    assert os.access(image / "postBuild", os.X_OK)
    assert (image / "requirements.txt").read_text() == STUDENT_LOCK.read_text()
    assert "jupyterhub==" in (image / "requirements.txt").read_text()
    assert (image / "workbook" / "kinlib" / "__init__.py").is_file()
    assert not (image / "workbook" / "autograder").exists()
    assert yaml.safe_load((image / "environment.yml").read_text())["dependencies"][1] == "pip"


def test_the_hub_config_is_python_and_pins_the_proxy(tmp_path):
    files = jupyterhub_course.write_hub_files(tmp_path, COURSE, tmp_path / "exchange",
                                              tmp_path / "python" / "bin" / "python")
    compile(files["config"].read_text(), str(files["config"]), "exec")
    lock = json.loads((files["proxy"] / "package-lock.json").read_text())
    assert lock["packages"]["node_modules/configurable-http-proxy"]["version"] == jupyterhub_course.PROXY_VERSION
    assert "integrity" in lock["packages"]["node_modules/configurable-http-proxy"]


def test_course_init_offers_jupyterhub():
    done = subprocess.run([sys.executable, "-m", "autograder", "course", "init", "--help"], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "--jupyterhub" in done.stdout, done.stderr
