# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.13: over-actuated disc, M = 11 tools on the rim, Q = 4 features on one side: converges.
# A (8 x 22) has singular values down to ~1e-5 (tools far from every feature): the damped
# pseudo-inverse (mu = 0.005) keeps those directions from dominating; with mu = 0 the tools
# saturate and the error stalls at ~4 mm.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_13_disc_overactuated_11_4
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, pinv_damping: 0.005, feedforward: true, quasi_static: false}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0.1, 0, 0], [0.08413, 0.05406, 0], [0.04154, 0.09096, 0], [-0.01423, 0.09898, 0], [-0.06549, 0.07557, 0], [-0.09595, 0.02817, 0], [-0.09595, -0.02817, 0], [-0.06549, -0.07557, 0], [-0.01423, -0.09898, 0], [0.04154, -0.09096, 0], [0.08413, -0.05406, 0]], max_speed: 0.05}
features: {points: [[0.08, 0, 0], [0.0673, 0.04325, 0], [0.0673, -0.04325, 0], [0.065, 0, 0]]}
target: {mode: offset, offsets: [[0.004, 0.002, 0], [0.003, 0.003, 0], [0.003, -0.003, 0], [0.004, 0, 0]]}
run: {duration: 15}
