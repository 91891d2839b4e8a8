# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.23 (second configuration): the default features with the tools placed farther
# from them (3.5-4.5 cm, 4-5 springs of the model mesh), no noise.
# With the receding-horizon controller (controller.type mpc, the thesis's next step 6.2.1.3):
# 10 periods of the twin's step response and a QP, where the PA's one-period law stalls;
# converges 20/20 seeds at a median 3.21 s (docs/comparison.md, "A receding-horizon controller").
# The rest as fig3_23_far_tools.yaml (b on, the twin open loop, so the step response: the
# quasi-static prediction has no b, and 4-5 springs from the tools it is slow: 20/20, 10.2 s).
scenario: fig3_23_far_tools_mpc
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools: {points: [[0.01, 0.01, 0.0625], [0.115, 0.01, 0.0625], [0.0625, 0.12, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.04, 0.045, 0.0625], [0.085, 0.045, 0.0625], [0.0625, 0.08, 0.0625]]}
target: {mode: offset, offsets: [[-0.005, 0.0, 0.008], [0.005, 0.0, 0.008], [0.0, 0.005, 0.008]]}
controller: {type: mpc, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false}
perception: {projection: 0}
sensor: {noise: none}
run: {duration: 20}
