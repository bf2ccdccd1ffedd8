"""``make bench`` works: a quick run of the cheap benchmarks writes well-formed rows.

Runs tests/benchmarks/run_all.py --quick on the kinematics, Jacobian, IK and
peer benchmarks (the peers' rows say "not installed" without the bench extra;
grading and the lecture page take minutes or a kernel and are left to
``make bench``). Checks the JSON's shape, never a timing.
"""
import json
import math
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
KEYS = ("group", "case", "value", "unit", "target", "met")


def test_quick_benchmark_run_writes_well_formed_rows(tmp_path):
    out = tmp_path / "bench.json"
    done = subprocess.run([sys.executable, str(REPO / "tests" / "benchmarks" / "run_all.py"), "--quick",
                           "--only", "kinematics", "jacobians", "ik", "peers", "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    report = json.loads(out.read_text())
    machine = report["machine"]
    assert machine["cpus"] >= 1 and len(machine["load_average"]) == 3
    assert machine["numpy"] and machine["blas_threads"]
    rows = report["rows"]
    assert rows and not report["errors"]
    for r in rows:
        assert all(key in r for key in KEYS), r
        assert isinstance(r["group"], str) and isinstance(r["case"], str) and isinstance(r["unit"], str)
        assert r["value"] is None or (isinstance(r["value"], float) and math.isfinite(r["value"])), r
        assert (r["target"] is None) == (r["met"] is None), r          # a target comes with a verdict
        assert r["met"] is None or isinstance(r["met"], bool), r
    groups = {r["group"] for r in rows}
    assert {"FK", "LBS", "view", "Jacobian", "Jacobian growth", "Jacobian speed-up", "IK lamp",
            "IK warm start", "IK hand", "peers robot-arm", "peers desk-lamp", "peers tentacle",
            "peers hand"} <= groups
    # every target of the issue that these modules measure has its row
    cases = " | ".join(r["case"] for r in rows if r["target"])
    for needle in ("vs finite differences", "exponent", "desk-lamp: best solver", "1 cm drag",
                   "ours LM: success"):
        assert needle in cases, needle
    # the table printed is the JSON's rows, one line each (plus header and rule)
    assert sum(1 for line in done.stdout.splitlines() if line.startswith(tuple(groups))) >= len(rows)
