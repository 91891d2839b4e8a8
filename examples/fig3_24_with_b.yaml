# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.24: the feed-forward term b included; converges.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_24_with_b
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0.03, 0.03, 0.0625], [0.095, 0.03, 0.0625], [0.0625, 0.095, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.04, 0.045, 0.0625], [0.085, 0.045, 0.0625], [0.0625, 0.08, 0.0625]]}
target: {mode: offset, offsets: [[-0.005, 0, 0.008], [0.005, 0, 0.008], [0, 0.005, 0.008]]}
run: {duration: 15, converge_hold: 1000}
