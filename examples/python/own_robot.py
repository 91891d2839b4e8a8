"""A robot written in Python, driving the cell through the registry: a stand-in for an arm
with its own SDK. Register it and name it in a config (robots.type: python_lagged):

    msmpy run examples/fig3_19_noise.yaml --out out/own_robot --plugin examples/python/own_robot.py \\
        --set robots.type=python_lagged

Its "SDK" here is a first-order lag on the twists (time constant 60 ms, as a velocity loop
that does not follow instantly) in front of the simulated cell's kinematic tools; a real one
would send the twists to its controller and read the tips back in tool_poses().
"""

from __future__ import annotations

import numpy as np

import msmpy


class LaggedRobot(msmpy.Robot):
    """Twists through a first-order lag (tau, s) of one control period's step (T, s)."""

    def __init__(self, tools: msmpy.Robot, period: float, tau: float = 0.06):
        super().__init__()
        self.tools, self.alpha = tools, period / (tau + period)
        self.current = np.zeros((tools.num_tools(), 3))

    def num_tools(self):
        return self.tools.num_tools()

    def send(self, twists, t):
        self.current = self.current + self.alpha * (np.asarray(twists) - self.current)
        self.tools.send(self.current, t)

    def stop(self, t):  # an arm's own stop: no lag
        self.current[:] = 0.0
        self.tools.send(self.current, t)

    def tool_poses(self):
        return self.tools.tool_poses()


msmpy.register_robot("python_lagged", lambda config, tools: LaggedRobot(tools, config.clock.dt * config.clock.rho))
