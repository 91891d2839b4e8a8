"""A control loop written in Python around msmpy's stages, driving an object that is not
the library's: a small Python "soft object" whose feature points follow an inverse-distance
blend of the tool displacements with a first-order lag (another physics than the model's).

The library gives the model twin, the feature, the controller (the PA, thesis (3.70)) and the
safety filter; the script owns the camera, the robot and the clock of its own loop, as a
user with their own cell would. Run: python examples/python/own_loop.py
"""

from __future__ import annotations

import numpy as np

import msmpy


class ToyObject:
    """Feature points at `features` (Q, 3) driven by tools at `tools` (M, 3): each feature
    moves towards sum_l w_ql d_l (d_l: tool l's displacement), w from inverse distances,
    with time constant `tau` (s)."""

    def __init__(self, tools, features, tau=0.15):
        self.tools0, self.feat0 = np.array(tools, float), np.array(features, float)
        dist = np.linalg.norm(self.feat0[:, None, :] - self.tools0[None, :, :], axis=2)
        w = 1.0 / (dist + 0.01) ** 2
        self.w = 0.8 * w / w.sum(axis=1, keepdims=True)
        self.tau = tau
        self.tools, self.features = self.tools0.copy(), self.feat0.copy()

    def step(self, u, dt):
        self.tools += np.asarray(u) * dt
        goal = self.feat0 + self.w @ (self.tools - self.tools0)
        self.features += (goal - self.features) * (1 - np.exp(-dt / self.tau))


def main(duration=12.0, seed=0, quiet=False):
    rng = np.random.default_rng(seed)
    top = 0.0625
    tool_points = np.array([[0.03, 0.03, top], [0.095, 0.03, top], [0.0625, 0.095, top]])
    feature_points = np.array([[0.045, 0.05, top], [0.08, 0.05, top], [0.0625, 0.075, top]])

    # The library's stages: the five lines of a PA controller for your own object.
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 300)
    clock = msmpy.ControlClock(dt=1.5e-3, rho=20)
    twin = msmpy.ModelTwin(
        msmpy.Model(mesh, msmpy.ModelParams(), [msmpy.nearest_node(mesh, p) for p in tool_points]), clock
    )
    feature = msmpy.PointFeature(3, [msmpy.nearest_node(mesh, p) for p in feature_points])
    pa = msmpy.ProposedController(twin.model, feature, clock, msmpy.PAOptions(gain=0.9))
    safety = msmpy.SafetyFilter(msmpy.SafetyOptions(max_speed=0.05, keep_direction=True), clock, num_tools=3)

    obj = ToyObject(tool_points, feature_points)
    target = feature_points + np.array([[-0.004, 0.0, 0.006], [0.004, 0.0, 0.006], [0.0, 0.004, 0.006]])
    s_star = feature.value(target)
    errors = []
    for h in range(int(round(duration / clock.period))):
        t = clock.time(h)
        markers = obj.features + rng.uniform(-2e-4, 2e-4, obj.features.shape)  # your camera
        u = pa.update(feature.value(markers), s_star, twin, t)  # (M, 3) m/s
        out = safety.filter(u, t, measured=True, stamp=t, twin=twin)
        obj.step(out.command, clock.period)  # your robot (and time passing)
        twin.advance(out.command)  # the twin moves with what the robot received
        errors.append(np.linalg.norm(obj.features - target, axis=1).max())
        if errors[-1] < 1e-3 and h > 10:
            break
    if not quiet:
        print(f"own_loop: {h + 1} periods, max point error {1e3 * errors[0]:.2f} mm -> {1e3 * errors[-1]:.2f} mm")
    return np.array(errors)


if __name__ == "__main__":
    main()
