"""Eye-to-hand calibration captured on an arm (msmpy.calibration, docs/robot_cell.md): an arm
whose controller is another process (as a real arm's is: joint velocities in, joints out over
a pipe), a camera written in Python that renders the four-dot target where the arm holds it,
and the session driving the arm through its poses; the pairs calibrate the arm's base."""

import json
import subprocess
import sys
import textwrap

import msmpy
import msmpy.calibration
import numpy as np
import pytest
from msmpy import cli

if not hasattr(msmpy, "capture_calibration"):
    pytest.skip("needs msm::visp", allow_module_level=True)

#: The fake arm controller: JSON lines on stdin, one answer each; it integrates the joint
#: velocities it is sent over its period (the motion until the next command), counts stops.
ARM = r"""
import json, sys
q, period, stops, commands = None, None, 0, 0
for line in sys.stdin:
    m = json.loads(line)
    if m["op"] == "hello":
        q, period = m["q"], m["period"]
    elif m["op"] == "velocity":
        q = [a + period * v for a, v in zip(q, m["qdot"])]
        commands += 1
    elif m["op"] == "stop":
        stops += 1
    print(json.dumps({"q": q, "stops": stops, "commands": commands}), flush=True)
    if m["op"] == "quit":
        break
"""

#: A Viper 850 seen from a camera 0.9 m away, its base where the session must find it.
Q0 = np.array([0.0, -0.9, 1.2, 0.0, 1.2, 0.0])
BASE = np.eye(4)
BASE[:3, 3] = [-0.65, 0.0625, 0.0]
E_M_O = np.diag([1.0, -1.0, -1.0, 1.0])  # the target 10 cm along the flange, facing back up it
E_M_O[:3, 3] = [0.05, 0.0, 0.1]


class ProcessArm(msmpy.ArmDriver):
    """An arm driver whose controller runs in another process."""

    def __init__(self, q0, period):
        super().__init__()
        self.proc = subprocess.Popen(
            [sys.executable, "-c", ARM], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.state = self.ask(op="hello", q=list(q0), period=period)

    def ask(self, **msg):
        self.proc.stdin.write(json.dumps(msg) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def joints(self):
        return np.array(self.state["q"])

    def joint_velocity(self, qdot):
        self.state = self.ask(op="velocity", qdot=np.asarray(qdot).tolist())

    def stop(self):
        self.state = self.ask(op="stop")

    def close(self):
        self.ask(op="quit")
        self.proc.wait(timeout=10)


class TargetCamera(msmpy.Sensor):
    """A colour camera that sees the target where the arm's joints put it."""

    def __init__(self, arm, lost=(), target=None):
        super().__init__()
        self.arm, self.lost, self.calls = arm, set(lost), 0
        self.target = target or msmpy.DotTarget()
        at = BASE @ msmpy.viper_flange_pose("viper850", Q0) @ E_M_O  # 0.9 m in front of the target at Q0
        self.camera = msmpy.camera_looking_at(at[:3, 3] + 0.9 * at[:3, 2], at[:3, 3])

    def acquire(self, t):
        self.calls += 1
        if self.calls - 1 in self.lost:
            return None
        wMo = BASE @ msmpy.viper_flange_pose("viper850", self.arm.joints()) @ E_M_O
        colour = msmpy.render_target(self.camera, wMo, self.target)
        depth = np.zeros((self.camera.height, self.camera.width), np.float32)
        return msmpy.Measurement(t, True, np.zeros((0, 3)), [msmpy.DepthFrame(self.camera, depth, colour)])


def test_a_session_captured_on_an_arm_in_another_process_finds_its_base(tmp_path):
    arm = ProcessArm(Q0, 0.01)
    try:
        camera = TargetCamera(arm, lost=[2])
        waited = []
        out = tmp_path / "pairs.txt"
        session = msmpy.calibration.capture(arm, camera, "viper850", poses=12, seed=3, out=str(out), wait=waited.append)
        assert session.skipped[0] == "pose 2: the sensor gave no frame"
        assert len(session.kept) + len(session.skipped) == 12 and len(session.kept) >= 9
        assert arm.state["stops"] == 1, "the arm stopped once, at the end"
        assert arm.state["commands"] > 12, "driven by joint velocities, not placed"
        assert session.seconds == pytest.approx(sum(waited))
        fMe, cMo = msmpy.read_calibration_pairs(str(out))
        assert len(fMe) == len(session.kept)
        fit = msmpy.calibrate_eye_to_hand(fMe, cMo)
        assert np.linalg.norm(fit.cMf[:3, 3] - BASE[:3, 3]) < 5e-3
        angle = np.arccos(np.clip((np.trace(fit.cMf[:3, :3].T @ BASE[:3, :3]) - 1) / 2, -1, 1))
        assert np.degrees(angle) < 0.5
        assert fit.rms_position > 0, "measured in images, not the truth"
    finally:
        arm.close()


def _calibrate_from_a_file(tmp_path, camera, *flags):
    """`msmpy calibrate` on a simulated arm and a camera (the expression `camera`, of `arm`)
    given as factories in a Python file, with --fit: its exit status and the cMf it wrote."""
    plugin = tmp_path / "cell.py"
    plugin.write_text(
        textwrap.dedent(
            f"""
            import msmpy
            from test_calibration import Q0, TargetCamera
            arm = msmpy.KinematicArmDriver(Q0, 0.01)
            def make_driver():
                return arm
            def make_camera():
                return {camera}
            """
        )
    )
    out, fit = tmp_path / "pairs.txt", tmp_path / "cMf.txt"
    args = ["calibrate", "--driver", f"{plugin}:make_driver", "--sensor", f"{plugin}:make_camera", *flags]
    args += ["--seed", "3", "--settle", "0", "--gain", "40", "--max-joint-speed", "5", "--out", str(out)]
    status = cli.main(args + ["--fit", str(fit)])
    return status, np.loadtxt(fit) if status == 0 else None


def test_msmpy_calibrate_runs_a_session_from_a_driver_and_a_camera_in_a_file(tmp_path):
    status, cMf = _calibrate_from_a_file(tmp_path, "TargetCamera(arm)", "--poses", "6")
    assert status == 0
    assert np.linalg.norm(cMf[:3, 3] - BASE[:3, 3]) < 0.01
    out = tmp_path / "pairs.txt"
    assert cli.main(["calibrate", "--driver", "nowhere.py", "--out", str(out)]) == 2  # names the flag


def test_msmpy_calibrate_on_an_apriltag_finds_the_base_and_names_a_wrong_id(tmp_path):
    assert msmpy.have_apriltag(), "scripts/setup.sh installs libapriltag-dev"
    tag = "TargetCamera(arm, target=msmpy.TagTarget(id=5, size=0.08, side=0.12))"
    status, cMf = _calibrate_from_a_file(tmp_path, tag, "--poses", "8", "--tag", "5")
    assert status == 0
    assert np.linalg.norm(cMf[:3, 3] - BASE[:3, 3]) < 0.01
    cam = msmpy.camera_looking_at([0.3, -0.3, 0.6], [0, 0, 0.05])
    image = msmpy.render_target(cam, np.eye(4), msmpy.TagTarget(id=5))
    with pytest.raises(RuntimeError, match=r"id 6 not in the image \(ids found: 5\)"):
        msmpy.measure_target_pose(image, cam, msmpy.TagTarget(id=6))


class HandHeldTarget(msmpy.Sensor):
    """Two colour cameras before a target a hand moves to a new place at every frame."""

    def __init__(self):
        super().__init__()
        self.cameras = [
            msmpy.camera_looking_at([0.3, -0.3, 0.6], [0, 0, 0.05]),
            msmpy.camera_looking_at([-0.35, -0.2, 0.55], [0, 0, 0.05]),
        ]
        self.k = 0

    def acquire(self, t):
        k, self.k = self.k, self.k + 1
        c, s = np.cos(0.8 * k), np.sin(0.8 * k)
        wMo = np.eye(4)
        wMo[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        wMo[:3, 3] = [0.03 * np.cos(2.0 * k), 0.03 * np.sin(2.0 * k), 0.05 + 0.005 * k]
        frames = []
        for cam in self.cameras:
            depth = np.zeros((cam.height, cam.width), np.float32)
            frames.append(msmpy.DepthFrame(cam, depth, msmpy.render_target(cam, wMo)))
        return msmpy.Measurement(t, True, np.zeros((0, 3)), frames)


def test_a_camera_rigs_extrinsics_from_a_target_moved_before_both(tmp_path):
    rig = HandHeldTarget()
    truth = np.linalg.inv(rig.cameras[0].pose) @ rig.cameras[1].pose
    fit = msmpy.calibration.capture_rig(rig, poses=12, out=str(tmp_path / "c0Mc1.txt"), wait=lambda s: None)
    assert np.linalg.norm(fit.aMb[:3, 3] - truth[:3, 3]) < 1e-3
    assert np.allclose(np.loadtxt(tmp_path / "c0Mc1.txt"), fit.aMb)
    plugin = tmp_path / "rig.py"
    plugin.write_text("from test_calibration import HandHeldTarget\ndef make():\n    return HandHeldTarget()\n")
    out = tmp_path / "cli.txt"
    assert cli.main(["calibrate", "--rig", "1", "--sensor", f"{plugin}:make", "--poses", "5", "--out", str(out)]) == 0
    assert np.linalg.norm(np.loadtxt(out)[:3, 3] - truth[:3, 3]) < 2e-3
