"""An Intel RealSense RGB-D camera (the thesis's D4xx family) as a sensor of the cell, through
librealsense's Python SDK (pyrealsense2, from PyPI).

Each acquisition waits for the camera's next frameset, aligns the depth to the colour image
(librealsense's ``align``: pixel (u, v) of both sees the same ray), runs the depth through the
filter chain (decimation, spatial, temporal, hole filling; each optional) and gives one
:class:`msmpy.DepthFrame` per camera: depth in metres (0 invalid), RGB, the colour stream's
intrinsics from the device, and the camera's pose in the control frame (eye-to-hand
calibration, ``msm_calibrate``). Distortion is not modelled: the D4xx colour stream's is
small, and the frames are those of a pinhole with the device's fx, fy, ppx, ppy.

Without hardware the same code runs on a recorded ``.bag`` (``bag=``) or on librealsense's
own software device (:class:`SoftwareCamera`, what the tests use).

    sensor = RealSenseSensor(pose=np.loadtxt("cMw.txt"))     # the first camera found
    msmpy.run(config, "out/real", sensor=sensor)            # config: sensor.type external
"""

from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from . import _core

#: The filters of the depth chain, in librealsense's recommended order.
FILTERS = ("decimation", "spatial", "temporal", "hole_filling")


def _rs():
    try:
        import pyrealsense2 as rs
    except ImportError as e:  # pragma: no cover - pyrealsense2 is in requirements-dev.txt
        raise ImportError("msmpy.realsense needs pyrealsense2 (pip install pyrealsense2)") from e
    return rs


class RealSenseSensor(_core.Sensor):
    """A RealSense camera as a Sensor: ``acquire(t)`` returns a Measurement of one RGB-D frame
    stamped ``t`` (None when no frameset arrived within ``timeout_ms``: the loop counts a lost
    measurement and the watchdog halts the tools if it lasts).

    ``pose``: 4 x 4 wMc, the camera frame in the control frame. ``source``: a callable that
    returns the next ``rs.composite_frame`` or None (default: a pipeline streaming depth z16
    and colour rgb8 at ``width`` x ``height`` and ``fps`` from the device ``serial``, the
    first found if None, or from the recording ``bag``). ``filters``: the names of FILTERS to
    apply, ``decimation``: its factor (the colour image is subsampled with it, the intrinsics
    scaled, so colour and depth stay registered)."""

    def __init__(
        self,
        pose=None,
        *,
        width: int = 640,
        height: int = 480,
        fps: int = 30,
        serial: Optional[str] = None,
        bag: Optional[str] = None,
        filters: Sequence[str] = ("spatial", "temporal", "hole_filling"),
        decimation: int = 2,
        source: Optional[Callable[[], object]] = None,
        timeout_ms: int = 1000,
    ):
        super().__init__()
        rs = _rs()
        unknown = [f for f in filters if f not in FILTERS]
        if unknown:
            raise ValueError(f"RealSenseSensor: unknown filter(s) {unknown} (known: {', '.join(FILTERS)})")
        if int(decimation) < 1:
            raise ValueError(f"RealSenseSensor: decimation must be >= 1, got {decimation}")
        self.pose = np.eye(4) if pose is None else np.asarray(pose, float)
        if self.pose.shape != (4, 4) or not np.all(np.isfinite(self.pose)):
            raise ValueError("RealSenseSensor: pose must be a finite 4 x 4 matrix (wMc)")
        self.filters = tuple(filters)
        self.decimation = int(decimation) if "decimation" in self.filters else 1
        self.timeout_ms = int(timeout_ms)
        self._align = rs.align(rs.stream.color)
        self._chain = []
        if "spatial" in self.filters:
            self._chain.append(rs.spatial_filter())
        if "temporal" in self.filters:
            self._chain.append(rs.temporal_filter())
        if "hole_filling" in self.filters:
            self._chain.append(rs.hole_filling_filter())
        self._pipeline = None
        if source is None:
            self._pipeline = rs.pipeline()
            cfg = rs.config()
            if bag:
                cfg.enable_device_from_file(bag, repeat_playback=False)
            elif serial:
                cfg.enable_device(serial)
            cfg.enable_stream(rs.stream.depth, width, height, rs.format.z16, fps)
            cfg.enable_stream(rs.stream.color, width, height, rs.format.rgb8, fps)
            self._pipeline.start(cfg)

            def source():
                ok, frames = self._pipeline.try_wait_for_frames(self.timeout_ms)
                return frames if ok else None

        self._source = source

    def name(self) -> str:
        return "realsense"

    def close(self) -> None:
        if self._pipeline is not None:
            self._pipeline.stop()
            self._pipeline = None

    def frame(self, frames) -> Optional["_core.DepthFrame"]:
        """One DepthFrame of a librealsense frameset (None if it lacks depth or colour)."""
        frames = self._align.process(frames)
        depth, colour = frames.get_depth_frame(), frames.get_color_frame()
        if not depth or not colour:
            return None
        for f in self._chain:
            depth = f.process(depth)
        depth = depth.as_depth_frame()
        intr = colour.get_profile().as_video_stream_profile().get_intrinsics()
        z = np.asarray(depth.get_data(), np.float32) * np.float32(depth.get_units())
        rgb = np.asarray(colour.get_data(), np.uint8)
        k = self.decimation
        if k > 1:  # subsample both: colour and depth stay registered, the intrinsics scaled
            z, rgb = z[::k, ::k], rgb[::k, ::k]
        camera = _core.PinholeCamera(
            width=z.shape[1],
            height=z.shape[0],
            px=intr.fx / k,
            py=intr.fy / k,
            u0=(intr.ppx + 0.5) / k - 0.5,
            v0=(intr.ppy + 0.5) / k - 0.5,
        )
        camera.pose = self.pose
        return _core.DepthFrame(camera, np.ascontiguousarray(z), np.ascontiguousarray(rgb))

    def acquire(self, t: float):
        frames = self._source()
        if frames is None:
            return None
        f = self.frame(frames)
        if f is None:
            return None
        return _core.Measurement(t, True, frames=[f])


class SoftwareCamera:
    """librealsense's software device as a RealSense: the frames pushed with :meth:`push`
    (depth in metres, RGB) go through librealsense's own streams, matcher and syncer, as a
    device's would; call it for the next frameset (a ``source`` of RealSenseSensor)."""

    def __init__(
        self,
        width: int,
        height: int,
        fx: float,
        fy: float,
        ppx: float,
        ppy: float,
        depth_units: float = 0.001,
        fps: int = 30,
    ):
        rs = _rs()
        self.rs, self.width, self.height, self.units = rs, width, height, depth_units
        self.device = rs.software_device()
        self._depth_sensor = self.device.add_sensor("Depth")
        self._colour_sensor = self.device.add_sensor("Color")
        intr = rs.intrinsics()
        intr.width, intr.height, intr.fx, intr.fy, intr.ppx, intr.ppy = width, height, fx, fy, ppx, ppy
        intr.model, intr.coeffs = rs.distortion.none, [0.0] * 5

        def stream(kind, uid, bpp, fmt):
            s = rs.video_stream()
            s.type, s.index, s.uid, s.width, s.height, s.fps, s.bpp, s.fmt = kind, 0, uid, width, height, fps, bpp, fmt
            s.intrinsics = intr
            return s

        self._depth_profile = self._depth_sensor.add_video_stream(stream(rs.stream.depth, 0, 2, rs.format.z16))
        self._colour_profile = self._colour_sensor.add_video_stream(stream(rs.stream.color, 1, 3, rs.format.rgb8))
        self._depth_sensor.add_read_only_option(rs.option.depth_units, depth_units)
        same = rs.extrinsics()
        same.rotation, same.translation = [1, 0, 0, 0, 1, 0, 0, 0, 1], [0, 0, 0]
        self._depth_profile.register_extrinsics_to(self._colour_profile, same)
        self.device.create_matcher(rs.matchers.dlr_c)
        self._sync = rs.syncer()
        self._depth_sensor.open(self._depth_profile)
        self._colour_sensor.open(self._colour_profile)
        self._depth_sensor.start(self._sync)
        self._colour_sensor.start(self._sync)
        self._count = 0
        self._kept = []  # the pixel buffers librealsense reads from

    def push(self, depth_m: np.ndarray, rgb: np.ndarray) -> None:
        """One frame: depth (H, W) in m (0 invalid), RGB (H, W, 3) uint8."""
        rs = self.rs
        z = np.ascontiguousarray(np.round(np.asarray(depth_m, float) / self.units).clip(0, 65535).astype(np.uint16))
        c = np.ascontiguousarray(np.asarray(rgb, np.uint8))
        if z.shape != (self.height, self.width) or c.shape != (self.height, self.width, 3):
            raise ValueError(
                f"SoftwareCamera.push: depth ({self.height}, {self.width}) and rgb "
                f"({self.height}, {self.width}, 3) expected, got {z.shape} and {c.shape}"
            )
        self._kept = [z, c]
        for sensor, profile, pixels, bpp in (
            (self._depth_sensor, self._depth_profile, z, 2),
            (self._colour_sensor, self._colour_profile, c, 3),
        ):
            f = rs.software_video_frame()
            f.pixels, f.bpp, f.stride = pixels, bpp, bpp * self.width
            f.timestamp, f.domain, f.frame_number = self._count * 33.0, rs.timestamp_domain.hardware_clock, self._count
            f.profile = profile.as_video_stream_profile()
            sensor.on_video_frame(f)
        self._count += 1

    def __call__(self, timeout_ms: int = 200):
        """The next frameset with both streams (None if none within the timeout)."""
        while True:
            ok, frames = self._sync.try_wait_for_frames(timeout_ms)
            if not ok:
                return None
            if frames.get_depth_frame() and frames.get_color_frame():
                return frames
