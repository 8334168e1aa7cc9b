"""EEDelta beside other manipulation environments: panda-gym's PandaPickAndPlace-v3
(PyBullet) and Gymnasium-Robotics' FetchPickAndPlace-v4 (MuJoCo), real-time factors under
random actions measured in the same run (the others by ``apps/rtf_others.py``, in an
interpreter that has them)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from arm6r_gym.apps.bench.env import measure_mode
from arm6r_gym.apps.bench.report import Row

__all__ = ["bench_compare"]

#: The comparison script: self-contained, so it runs in another interpreter.
RTF_OTHERS = Path(__file__).resolve().parent.parent / "rtf_others.py"


def bench_compare(others_python: str | None = None, steps: int = 2000) -> list[Row]:
    """EEDelta's real-time factor beside panda-gym's PandaPickAndPlace-v3 and
    Gymnasium-Robotics' FetchPickAndPlace-v4, all with random actions, measured in the same
    run. The others run in ``others_python`` (an interpreter with panda-gym,
    gymnasium-robotics and mujoco<3.4; default this one, with the ``compare`` extra)."""
    m = measure_mode("EEDelta", steps, use_policy=False)
    ours = m["sim_time"] / m["wall"]
    proc = subprocess.run([others_python or sys.executable, str(RTF_OTHERS), str(steps)], capture_output=True,
                          text=True, timeout=1800)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("[")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"the comparison script failed: {proc.stderr.strip().splitlines()[-1:]}")
    others = json.loads(lines[-1])
    best = max((o["real_time_factor"] for o in others if "error" not in o), default=None)
    rows = []
    for other in others:
        if "error" in other:
            rows.append(Row(f"{other['env_id']}: not measured ({other['error'][:60]})", float("nan"),
                            "sim s / wall s", "—", float("nan"), ""))
            continue
        rows.append(Row("EEDelta: real-time factor, random actions (50 ms steps)", ours, "sim s / wall s",
                        f"{other['env_id']} ({1000 * other['control_period_s']:.0f} ms steps)",
                        other["real_time_factor"], "≥ 4× the best" if other["real_time_factor"] == best else ""))
    return rows
