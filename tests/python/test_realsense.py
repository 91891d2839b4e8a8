"""A RealSense camera without hardware: librealsense's own software device (not a mock of
ours) streams depth (z16) and colour (rgb8) frames through its matcher, syncer, align and
filters into msmpy.realsense.RealSenseSensor, which gives the cell's DepthFrame."""

import numpy as np
import pyrealsense2  # noqa: F401 - a test dependency (requirements-dev.txt): never skipped
import pytest

import msmpy
from msmpy.realsense import RealSenseSensor, SoftwareCamera

W, H = 64, 48


def scene(rng, z=0.6, noise=0.0):
    depth = np.full((H, W), z) + noise * rng.standard_normal((H, W))
    rgb = np.zeros((H, W, 3), np.uint8)
    rgb[..., 2] = 180
    rgb[20:26, 30:36] = (220, 35, 30)  # a marker
    return depth, rgb


def first(sensor, camera, depth, rgb, t=0.0):
    """The sensor's measurement of a pushed frame (the syncer's first frameset may lack depth)."""
    for _ in range(3):
        camera.push(depth, rgb)
        m = sensor.acquire(t)
        if m is not None:
            return m
    raise AssertionError("no frameset with depth and colour")


def test_frames_come_through_librealsense_with_its_intrinsics_units_and_colour():
    rng = np.random.default_rng(1)
    camera = SoftwareCamera(W, H, fx=60.0, fy=61.0, ppx=31.5, ppy=23.5)
    pose = np.eye(4)
    pose[:3, 3] = (0.1, 0.0, 0.6)
    sensor = RealSenseSensor(pose, source=camera, filters=())
    depth, rgb = scene(rng)
    m = first(sensor, camera, depth, rgb, t=0.25)
    assert m.valid and m.stamp == 0.25
    (f,) = m.frames
    assert (f.camera.width, f.camera.height) == (W, H)
    assert (f.camera.px, f.camera.py, f.camera.u0, f.camera.v0) == (60.0, 61.0, 31.5, 23.5)
    np.testing.assert_allclose(f.camera.pose, pose)
    np.testing.assert_allclose(f.depth, 0.6, atol=5e-4)  # millimetre units
    np.testing.assert_array_equal(f.colour, rgb)  # registered: pixel for pixel
    assert sensor.name() == "realsense"


def test_the_filter_chain_smooths_and_fills_and_decimation_keeps_colour_registered():
    rng = np.random.default_rng(2)
    camera = SoftwareCamera(W, H, fx=60.0, fy=60.0, ppx=31.5, ppy=23.5)
    depth, rgb = scene(rng, noise=0.004)
    depth[10:14, 10:14] = 0  # a hole
    raw = first(RealSenseSensor(source=camera, filters=()), camera, depth, rgb).frames[0]
    assert (raw.depth[10:14, 10:14] == 0).all()
    filtered = first(RealSenseSensor(source=camera, filters=("spatial", "hole_filling")), camera, depth, rgb).frames[0]
    assert (filtered.depth[10:14, 10:14] > 0).all()  # hole filled
    inner = slice(16, 40)
    assert filtered.depth[inner, inner].std() < 0.8 * raw.depth[inner, inner].std()  # smoothed
    half = first(RealSenseSensor(source=camera, filters=("decimation",), decimation=2), camera, depth, rgb).frames[0]
    assert (half.camera.width, half.camera.height) == (W // 2, H // 2)
    assert half.camera.px == 30.0
    np.testing.assert_array_equal(half.colour, rgb[::2, ::2])
    # the marker's centre is where the scaled intrinsics put it: (u + 0.5) / 2 - 0.5
    assert np.allclose(half.camera.u0, (31.5 + 0.5) / 2 - 0.5)


def test_bad_options_are_refused_naming_them():
    camera = SoftwareCamera(W, H, fx=60.0, fy=60.0, ppx=31.5, ppy=23.5)
    with pytest.raises(ValueError, match="unknown filter"):
        RealSenseSensor(source=camera, filters=("median",))
    with pytest.raises(ValueError, match="pose"):
        RealSenseSensor(np.eye(3), source=camera)
    with pytest.raises(ValueError, match="SoftwareCamera.push"):
        camera.push(np.zeros((2, 2)), np.zeros((2, 2, 3), np.uint8))
