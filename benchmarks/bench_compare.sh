#!/usr/bin/env bash
# EEDelta beside panda-gym's PandaPickAndPlace-v3 and Gymnasium-Robotics' FetchPickAndPlace-v4,
# the others in a venv of their own (gymnasium-robotics 1.4.2 needs mujoco<3.4).
set -euo pipefail
venv=${1:-/tmp/arm6r-compare-venv}
[ -x "$venv/bin/python" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q panda-gym gymnasium-robotics "mujoco<3.4"; }
arm6r bench --only compare --others-python "$venv/bin/python"
