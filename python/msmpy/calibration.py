"""Eye-to-hand calibration captured on a real cell (thesis 4.2.1; docs/robot_cell.md).

The session ``msm_calibrate --simulate CONFIG --arm I --images`` runs on the simulated cell,
run on real parts: an arm behind its driver (an :class:`msmpy.ArmDriver` subclass over the
arm's own SDK, joint velocities in, joints out), a camera behind :class:`msmpy.Sensor` (e.g.
:class:`msmpy.realsense.RealSenseSensor`), and the four-dot target (:class:`msmpy.DotTarget`)
on the effector. The arm is driven through joint poses about where it stands, held still at
each, and the target's pose is measured in the colour frame; the pairs are written as
``msm_calibrate PAIRS.txt --out cMf.txt`` reads them, and fitted here too::

    session = msmpy.calibration.capture(MyArm(), RealSenseSensor(), "viper850", poses=20, out="pairs.txt")
    fit = msmpy.calibrate_eye_to_hand(session.fMe, session.cMo)   # fit.cMf: robots.arms[i].base_file

or from the command line, ``msmpy calibrate --driver arm.py:make_driver --sensor realsense
--model viper850 --out pairs.txt --fit cMf.txt``.
"""

from __future__ import annotations

import runpy
from collections.abc import Sequence
from typing import Callable, Union

import numpy as np

from . import _core

#: An arm's flange pose fMe (4 x 4) at joints q: a Viper's model name, or a function.
Flange = Union[str, Callable[[np.ndarray], np.ndarray]]


def capture(
    driver: _core.ArmDriver,
    sensor: _core.Sensor,
    flange: Flange,
    *,
    poses: int | Sequence[Sequence[float]] = 20,
    seed: int = 1,
    target: _core.DotTarget | _core.TagTarget | None = None,
    options: _core.CaptureOptions | None = None,
    out: str | None = None,
    wait: Callable[[float], None] | None = None,
) -> _core.CalibrationCapture:
    """Captures a calibration session (msmpy.capture_calibration) and writes its pairs to `out`.

    `flange`: "viper850" | "viper650" (ViSP's model) or a function q -> fMe; `poses`: how many
    joint poses to draw about the arm's joints now (msmpy.calibration_joint_poses, a Viper's
    limits; `seed` the draw), or the joint poses themselves (any arm). `wait(seconds)`: the
    clock (None: real time). Poses the camera does not see are left out, listed in `skipped`;
    the arm is stopped at the end and on every error."""
    if isinstance(flange, str):
        model = flange
        flange_pose = lambda q: _core.viper_flange_pose(model, q)
        if isinstance(poses, int):
            poses = _core.calibration_joint_poses(model, np.asarray(driver.joints(), float), poses, seed)
    elif isinstance(poses, int):
        raise ValueError("capture: poses must be the joint poses themselves when flange is a function")
    else:
        flange_pose = flange
    joint_poses = [np.asarray(q, float) for q in poses]
    session = _core.capture_calibration(
        driver,
        flange_pose,
        joint_poses,
        sensor,
        target or _core.DotTarget(),
        options or _core.CaptureOptions(),
        wait,
    )
    if out:
        _core.write_calibration_pairs(
            out,
            session.fMe,
            session.cMo,
            f"{len(session.fMe)} pairs (fMe, then cMo) captured by msmpy.calibration.capture, "
            f"{len(session.skipped)} poses left out, {session.seconds:.1f} s",
        )
    return session


_plugins: dict = {}


def capture_rig(
    sensor: _core.Sensor,
    *,
    poses: int = 20,
    cameras: tuple[int, int] = (0, 1),
    target: _core.DotTarget | _core.TagTarget | None = None,
    options: _core.RigCaptureOptions | None = None,
    out: str | None = None,
    wait: Callable[[float], None] | None = None,
) -> _core.ExtrinsicsResult:
    """A camera rig's extrinsics captured (msmpy.capture_rig): move the target before the
    cameras until `poses` pairs are seen by both; camera `cameras[1]`'s pose in camera
    `cameras[0]`'s frame (fit.aMb) is written to `out` as a 4 x 4 transform."""
    options = options or _core.RigCaptureOptions()
    options.poses, options.camera_a, options.camera_b = poses, cameras[0], cameras[1]
    session = _core.capture_rig(sensor, target or _core.DotTarget(), options, wait)
    fit = _core.camera_extrinsics(session.aMo, session.bMo)
    if out:
        _core.write_transform(
            fit.aMb,
            out,
            f"camera {cameras[1]} in camera {cameras[0]}'s frame from {len(session.aMo)} target poses "
            f"(msmpy.calibration.capture_rig); rms residual {1e3 * fit.rms_position:.3f} mm",
        )
    return fit


def load_object(spec: str, what: str):
    """`FILE.py:NAME` -> NAME() of that file (a factory of a driver or a sensor). A file is run
    once: a driver and a sensor from the same file share its globals (a simulated camera that
    sees the simulated arm)."""
    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py"):
        raise ValueError(f"{what}: expected FILE.py:NAME (a factory in a Python file), got '{spec}'")
    if path not in _plugins:
        try:
            _plugins[path] = runpy.run_path(path, run_name="msmpy_plugin")
        except OSError as e:
            raise ValueError(f"{what}: cannot read '{path}': {e.strerror}") from None
    namespace = _plugins[path]
    if not callable(namespace.get(name)):
        raise ValueError(f"{what}: '{path}' has no function '{name}'")
    return namespace[name]()
