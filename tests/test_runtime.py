"""The process-wide settings: made by configure() only, user values kept."""

import json
import os
import subprocess
import sys

CODE = """
import json, os
import hybrid, hybrid.sph, hybrid.vof_fem.pressure
before = {k: os.environ.get(k) for k in ("SCOTCH_PTHREAD_NUMBER", "OMP_WAIT_POLICY")}
from hybrid.runtime import configure
first = configure()
print(json.dumps({"before": before, "first": first, "again": configure()}))
"""


def _run(env):
    out = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _clean_env():
    return {k: v for k, v in os.environ.items()
            if k not in ("SCOTCH_PTHREAD_NUMBER", "OMP_WAIT_POLICY", "OMP_NUM_THREADS")}


def test_importing_sets_nothing_configure_sets_the_defaults():
    r = _run(_clean_env())
    assert r["before"] == {"SCOTCH_PTHREAD_NUMBER": None, "OMP_WAIT_POLICY": None}
    assert r["first"] == {"SCOTCH_PTHREAD_NUMBER": "1", "OMP_WAIT_POLICY": "PASSIVE",
                          "openmp_threads": 1}
    assert r["again"] == r["first"]


def test_values_set_by_the_user_win():
    env = {**_clean_env(), "SCOTCH_PTHREAD_NUMBER": "2", "OMP_WAIT_POLICY": "ACTIVE",
           "OMP_NUM_THREADS": "2"}
    r = _run(env)
    assert r["first"] == {"SCOTCH_PTHREAD_NUMBER": "2", "OMP_WAIT_POLICY": "ACTIVE",
                          "openmp_threads": None}
