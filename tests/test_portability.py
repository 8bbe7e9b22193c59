"""The simulator gives the same numbers, bit for bit, when numba compiles for another x86-64 target.

What makes a run differ between two machines is the controller's last digits, not the simulator
(``../shared/measurements/portability``, docs/uncertainty.md). This keeps the second half true: the same
controller and scenario simulated in two processes, one with numba compiling for the host CPU and one for
``NUMBA_CPU_NAME=generic`` (baseline x86-64: no AVX, no FMA), each with its own kernel cache, must give
identical traces (sha256 of every signal) and settling times. Reference: the other process's run.

Slow (two kernel compilations, about 40 s): not in the default run; ``.ci/run`` runs it.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

SCRIPT = r"""
import hashlib, json, warnings
import numpy as np
import gantry
from gantry.motion.profile import head_profile, thesis_profile
warnings.simplefilter("ignore")
exp = gantry.load_experiment("experiments/default.yaml")
K = gantry.design(exp.designs[1], exp.model.parameters())
out = {"controller": hashlib.sha256(b"".join(np.ascontiguousarray(K.arrays[k]).tobytes()
                                             for k in sorted(K.arrays))).hexdigest()}
for dist in (10, 500):
    run = gantry.simulate(gantry.scenario("p", thesis_profile(dist, "smooth"), 0.8, K, head_profile=head_profile(),
                                          simulation=exp.simulation))
    out[f"{dist}.signals"] = {k: hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest()
                              for k, v in sorted(run.signals.items())}
    out[f"{dist}.settling"] = {k: (v.settled, v.time_ms) for k, v in run.metrics.by_signal().items()}
print(json.dumps(out, default=float))
"""


def _run(cpu: str | None, cache) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["NUMBA_CACHE_DIR"] = str(cache)
    if cpu:
        env["NUMBA_CPU_NAME"] = cpu
    res = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=600,
                         cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="the targets compared are x86-64 ones")
def test_the_simulator_is_bit_identical_for_host_and_generic_x86_64(tmp_path):
    host = _run(None, tmp_path / "host")
    generic = _run("generic", tmp_path / "generic")
    assert host["controller"] == generic["controller"]          # the same controller in both
    assert len(host["500.signals"]) > 10
    assert host == generic
