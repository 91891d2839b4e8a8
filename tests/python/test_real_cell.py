"""msmpy run on a real cell (run.real_cell): no simulated world is built; the camera is a
recorded RGB-D session replayed (sensor.type depth_replay: colour and depth, as a real
camera's frames would be written), the arm a fake robot controller in another process that
takes the tool velocities over a pipe, at real time (the loop paced on the wall clock)."""

import json
import subprocess
import sys

import numpy as np
import pytest

import msmpy
from conftest import rgbd_config

if "image_markers" not in msmpy.registered_types("perception") or "depth_replay" not in msmpy.registered_types(
    "sensor"
):
    pytest.skip("needs msm::visp and msm::pcl", allow_module_level=True)

#: The fake robot controller: JSON lines on stdin, one answer line each; integrates the
#: velocities it is sent over their period.
SERVER = r"""
import json, sys
poses, period, sent = None, None, 0
for line in sys.stdin:
    m = json.loads(line)
    if m["op"] == "hello":
        poses, period = m["tools"], m["period"]
    elif m["op"] == "send":
        sent += any(abs(v) > 0 for row in m["twists"] for v in row)
        poses = [[p + period * v for p, v in zip(pr, vr)] for pr, vr in zip(poses, m["twists"])]
    elif m["op"] == "quit":
        print(json.dumps({"sent": sent, "poses": poses}), flush=True)
        break
    print(json.dumps({"poses": poses}), flush=True)
"""


class ProcessArm(msmpy.Robot):
    """A robot whose controller is another process (as a real arm's is)."""

    def __init__(self, tools, period):
        super().__init__()
        self.proc = subprocess.Popen(
            [sys.executable, "-c", SERVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.tools = np.asarray(tools, float)
        self.poses = self.ask(op="hello", tools=self.tools.tolist(), period=period)["poses"]

    def ask(self, **msg):
        self.proc.stdin.write(json.dumps(msg) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def num_tools(self):
        return len(self.tools)

    def send(self, twists, t):
        self.poses = self.ask(op="send", twists=np.asarray(twists).tolist(), t=t)["poses"]

    def tool_poses(self):
        return np.asarray(self.poses)

    def close(self):
        out = self.ask(op="quit")
        self.proc.wait(timeout=10)
        return out


def test_a_replayed_session_and_a_robot_process_run_at_real_time(tmp_path):
    sim = rgbd_config()
    sim["sensor.record"] = str(tmp_path / "session")
    recorded = msmpy.run(sim, tmp_path / "sim", quiet=True)
    assert recorded["periods"] == 10

    arms = []
    msmpy.register_robot("process_arm", lambda config, tools: arms.append(ProcessArm(config.tools, 0.03)) or arms[-1])
    real = rgbd_config()
    real["run.real_cell"] = True
    real["sensor.type"] = "depth_replay"
    real["sensor.replay"] = str(tmp_path / "session")
    real["robots.type"] = "process_arm"
    s = msmpy.run(real, tmp_path / "real", quiet=True)
    out = arms[-1].close()
    assert s["periods"] == 10 and s["end_reason"] == "time_limit", s["end_reason"]
    assert s["wall_time_s"] >= 0.3 - 1e-6  # paced: never faster than the wall clock
    assert out["sent"] >= 9  # the commands reached the other process...
    assert np.abs(np.asarray(out["poses"]) - np.asarray(real.tools)).max() > 1e-5  # ...and moved its tools
    log = msmpy.read_log(tmp_path / "real")
    assert np.isnan(log["truth"]).all()  # no simulated world: no truth
    assert np.isfinite(log["measurement"]).all()  # the markers found in the replayed images
    assert log["point_state_names"][0] == "seen" and (log["point_state"] == 0).all()  # each marker seen
    # the same markers as the simulated run found in the same frames
    np.testing.assert_allclose(log["measurement"][0], msmpy.read_log(tmp_path / "sim")["measurement"][0], atol=1e-9)


def test_an_external_sensor_must_be_given(tmp_path):
    c = rgbd_config()
    c["run.real_cell"] = True
    c["sensor.type"] = "external"
    with pytest.raises(ValueError, match="sensor.type external"):
        msmpy.run(c, tmp_path / "run", quiet=True)
    assert not (tmp_path / "run").exists()  # refused before the run folder was made
