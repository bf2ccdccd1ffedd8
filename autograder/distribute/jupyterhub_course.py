"""The course on JupyterHub: what ``course init DIR --jupyterhub`` adds to the course.

One server, ``DIR/jupyterhub/`` (``write_hub_files``): ``jupyterhub_config.py``
(JupyterHub on 127.0.0.1, PAM logins, ``LocalProcessSpawner`` starting each
student's server as their own Unix account from the students' Python), the
formgrader as a hub service for the group ``formgrade-COURSE`` only,
``student-config/nbgrader_config.py`` (where the exchange is) and ``proxy/``,
configurable-http-proxy pinned to ``PROXY_VERSION`` (``install_proxy``).

Kubernetes, ``DIR/kubernetes/`` (``write_kubernetes_files``, untested on a
cluster): ``z2jh-values.yaml`` for the Zero to JupyterHub Helm chart
(``check_z2jh_values`` checks the keys it must have) and ``image/``, a
repo2docker recipe for the single-user image.
Design notes: docs/internals.md, section autograder/distribute/jupyterhub_course.py.
"""
from __future__ import annotations

import os
import pwd
import shutil
import subprocess
import sys
from pathlib import Path
from string import Template

from .release import REPO, STUDENT_FILES, STUDENT_LOCK

HUB_FILES = Path(__file__).with_name("hub_files")
GRADER_ROOT = Path(__file__).resolve().parents[2]
"""The folder holding this grader's ``autograder`` package (and ``kinlib``)."""
PROXY_VERSION = "5.3.0"   # configurable-http-proxy, as hub_files/proxy/package-lock.json pins it
HUB_PORT, HUB_API_PORT, PROXY_API_PORT, FORMGRADER_PORT = 8000, 8081, 8001, 9999

README = """## On JupyterHub (`jupyterhub/`)

Once: `cd {hub}/proxy && npm ci` (configurable-http-proxy {proxy}, pinned by its package-lock.json).
Start, as root: `{python} -m jupyterhub -f {hub}/jupyterhub_config.py`, then open http://127.0.0.1:{port}/.
Students in the Unix group `students-{course_id}` (`groupadd`, `usermod -aG`) log in with their password;
each server runs as the student, from `{student_bin}`. You (group `formgrade-{course_id}`) grade at
`/services/{service}/formgrader`.
`kubernetes/`: Zero to JupyterHub values and a repo2docker image for Kubernetes, untested on a cluster.
"""


def formgrader_service(course_id: str) -> str:
    """The hub service's name for the course's formgrader (also its URL: /services/NAME/)."""
    return f"formgrader-{course_id}"


def instructor_name() -> str:
    """The Unix account running ``course init``: the formgrader's account and the hub's admin."""
    return pwd.getpwuid(os.geteuid()).pw_name


def service_environment(root: Path, student_bin: Path) -> dict:
    """The formgrader's environment: HOME, Jupyter, IPython and matplotlib state under the
    course's ``home/`` (as ``nbgrader_course.course_environment``), PATH with the students'
    Python first (nbgrader runs ``alembic`` from PATH), and PYTHONPATH the folder of this
    grader's ``autograder`` package: the course's ``nbgrader_config.py`` names the grader's
    own autograde step (``nbgrader_test_cells.GraderCases``), which the students' Python
    does not have (it has no ``autograder``)."""
    home = root / "home"
    return {"HOME": str(home), "JUPYTER_CONFIG_DIR": str(home / "jupyter-config"),
            "JUPYTER_DATA_DIR": str(home / "jupyter-data"),
            "JUPYTER_RUNTIME_DIR": str(home / "jupyter-runtime"), "IPYTHONDIR": str(home / "ipython"),
            "MPLCONFIGDIR": str(home / "mpl"), "XDG_CACHE_HOME": str(home / ".cache"),
            "MPLBACKEND": "Agg",
            "PATH": os.pathsep.join([str(student_bin), "/usr/local/bin", "/usr/bin", "/bin"]),
            "PYTHONPATH": str(GRADER_ROOT)}


def hub_config(root: Path, course_id: str, student_python: Path, ip: str = "127.0.0.1",
               port: int = HUB_PORT, hub_port: int = HUB_API_PORT,
               proxy_api_port: int = PROXY_API_PORT, formgrader_port: int = FORMGRADER_PORT) -> str:
    """The text of ``jupyterhub_config.py`` for the course in ``root`` (see the module)."""
    student_bin = Path(student_python).parent
    instructor = instructor_name()
    as_root = os.geteuid() == 0
    return Template((HUB_FILES / "jupyterhub_config.py.template").read_text()).substitute(
        course_id=course_id, course_root=repr(str(root)), student_bin=repr(str(student_bin)),
        hub_python=student_python, config=root / "jupyterhub" / "jupyterhub_config.py",
        ip=repr(ip), ip_text=ip, port=int(port), hub_port=int(hub_port),
        proxy_api_port=int(proxy_api_port),
        formgrader_port=int(formgrader_port), instructor=repr(instructor),
        service=formgrader_service(course_id),
        # the hub runs services as itself unless told; a root formgrader needs --allow-root
        allow_root=', "--allow-root"' if as_root else "",
        service_user="" if as_root else f"\n    \"user\": {instructor!r},",
        service_environment="{" + "".join(f"\n        {name!r}: {value!r}," for name, value in
                                          service_environment(root, student_bin).items()) + "\n    }")


def write_hub_files(root, course_id: str, exchange, student_python) -> dict[str, Path]:
    """Write ``DIR/jupyterhub/`` and ``DIR/kubernetes/`` for the course in ``root``
    (see the module); returns ``{"config", "proxy", "values", "image"}`` paths.

    Parameters
    ----------
    root : Path
        The course folder (``course init DIR``).
    course_id : str
        nbgrader's course id (names the formgrader service and the groups).
    exchange : Path
        The course's exchange (the students' nbgrader config names it).
    student_python : Path
        ``bin/python`` of the students' Python: the hub, each student's server and
        the formgrader run its ``jupyterhub``.
    """
    root, student_python = Path(root), Path(student_python)
    hub = root / "jupyterhub"
    (hub / "student-config").mkdir(parents=True, exist_ok=True)
    config = hub / "jupyterhub_config.py"
    config.write_text(hub_config(root, course_id, student_python))
    (hub / "student-config" / "nbgrader_config.py").write_text(
        "# Every student's server on the hub: where the course's exchange is.\n"
        f"c = get_config()\nc.Exchange.root = {str(exchange)!r}\n")
    shutil.copytree(HUB_FILES / "proxy", hub / "proxy", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("node_modules"))
    for path in [hub, hub / "student-config", *(hub / "student-config").iterdir()]:
        os.chmod(path, 0o755 if path.is_dir() else 0o644)   # each student's server reads it
    return {"config": config, "proxy": hub / "proxy", **write_kubernetes_files(root, course_id)}


def write_kubernetes_files(root: Path, course_id: str) -> dict[str, Path]:
    """``DIR/kubernetes/z2jh-values.yaml`` and ``DIR/kubernetes/image/`` (repo2docker:
    environment.yml, postBuild, requirements.txt from the lock, the workbook's kinlib)."""
    folder = Path(root) / "kubernetes"
    image = folder / "image"
    image.mkdir(parents=True, exist_ok=True)
    shutil.copy(STUDENT_LOCK, image / "requirements.txt")
    workbook = image / "workbook"
    shutil.copytree(REPO / "kinlib", workbook / "kinlib", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copy(STUDENT_FILES / "pyproject.toml", workbook / "pyproject.toml")
    version = "%d.%d" % sys.version_info[:2]
    (image / "environment.yml").write_text(
        "# repo2docker: the Python of the single-user image; postBuild installs the lock with pip.\n"
        f"name: kinematics-workbook\nchannels: [conda-forge]\ndependencies:\n"
        f"  - python={version}\n  - pip\n")
    post_build = image / "postBuild"
    post_build.write_text(
        "#!/bin/bash\n"
        "# repo2docker runs this after environment.yml: exactly the lock's student-accounts set\n"
        "# (jupyterhub-singleuser, nbgrader, the workbook's packages), then the workbook's kinlib.\n"
        "set -euo pipefail\n"
        "pip install --require-hashes --no-deps -r requirements.txt\n"
        "pip install --no-deps --no-build-isolation ./workbook\n"
        "pip check\n")
    post_build.chmod(0o755)
    values = folder / "z2jh-values.yaml"
    values.write_text(Template((HUB_FILES / "z2jh-values.yaml.template").read_text()).substitute(
        course_id=course_id, service=formgrader_service(course_id), instructor=instructor_name(),
        formgrader_port=FORMGRADER_PORT, tag="0.1.0"))
    return {"values": values, "image": image}


# The keys of the Zero to JupyterHub chart's values.schema.yaml (jupyterhub/values.schema.yaml)
# under hub and singleuser that a course may use; the schema refuses any other.
Z2JH_HUB_KEYS = {"config", "services", "loadRoles", "extraConfig", "extraFiles", "extraEnv", "image",
                 "db", "baseUrl", "resources", "extraVolumes", "extraVolumeMounts"}
Z2JH_SINGLEUSER_KEYS = {"image", "cmd", "defaultUrl", "storage", "extraFiles", "extraEnv", "uid",
                        "fsGid", "cpu", "memory", "lifecycleHooks", "networkPolicy", "profileList"}


def check_z2jh_values(values: dict, course_id: str) -> list[str]:
    """What ``values`` (z2jh-values.yaml, loaded) lacks of what the Zero to JupyterHub
    chart needs for this course; ``[]`` when nothing. Checks the keys the chart's schema
    defines where we use them: ``singleuser.image.name``/``tag``, ``singleuser.cmd``,
    ``hub.services.NAME.url``/``apiToken``, and ``hub.loadRoles`` giving the formgrader's
    token and its group's access (``scopes``, ``services``/``groups`` lists)."""
    problems = []
    service = formgrader_service(course_id)
    # the chart's schema allows no other keys there (additionalProperties: false)
    for section, allowed in (("hub", Z2JH_HUB_KEYS), ("singleuser", Z2JH_SINGLEUSER_KEYS)):
        for key in sorted(set(values.get(section) or {}) - allowed):
            problems.append(f"z2jh-values.yaml: {section}.{key} is not a key of the chart's {section}")

    def at(path: str):
        node = values
        for key in path.split("."):
            if not isinstance(node, dict) or key not in node:
                problems.append(f"z2jh-values.yaml: {path} is missing")
                return None
            node = node[key]
        return node

    for path in ("singleuser.image.name", "singleuser.image.tag", "singleuser.cmd",
                 f"hub.services.{service}.url", f"hub.services.{service}.apiToken"):
        if at(path) is not None and not isinstance(at(path), str):
            problems.append(f"z2jh-values.yaml: {path} must be a string")
    roles = at("hub.loadRoles") or {}
    for name, role in roles.items():
        for key in ("scopes", "services", "groups", "users"):
            if key in (role or {}) and not isinstance(role[key], list):
                problems.append(f"z2jh-values.yaml: hub.loadRoles.{name}.{key} must be a list")
    if not any(service in (role or {}).get("services", []) for role in roles.values()):
        problems.append(f"z2jh-values.yaml: no role in hub.loadRoles names the service {service}")
    if not any(f"access:services!service={service}" in (role or {}).get("scopes", [])
               for role in roles.values()):
        problems.append(f"z2jh-values.yaml: no role in hub.loadRoles gives access to {service}")
    return problems


def install_proxy(folder: Path, timeout: int = 600) -> Path:
    """``npm ci`` in ``folder`` (a copy of hub_files/proxy: package.json and its lock);
    returns the ``configurable-http-proxy`` it installed. RuntimeError with npm's output."""
    done = subprocess.run(["npm", "ci", "--ignore-scripts", "--no-audit", "--no-fund"], cwd=folder,
                          capture_output=True, text=True, timeout=timeout)
    proxy = Path(folder) / "node_modules" / ".bin" / "configurable-http-proxy"
    if done.returncode != 0 or not proxy.exists():
        raise RuntimeError(f"npm ci in {folder} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    return proxy


def readme_section(root: Path, course_id: str, student_python: Path) -> str:
    """The course README's section on starting the hub."""
    return README.format(hub=Path(root) / "jupyterhub", proxy=PROXY_VERSION, python=student_python,
                         port=HUB_PORT, course_id=course_id, student_bin=Path(student_python).parent,
                         service=formgrader_service(course_id))
