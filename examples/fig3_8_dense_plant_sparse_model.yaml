# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the default cell (examples/default.yaml) is the honest world of a FEM plant under gravity
# on a table. Every config key's default is this scenario's but the controller's (CellConfig.defaults()
# and CellConfig.thesis_default(), the thesis's law set below).
# The thesis's default scenario (Fig. 3.8): the 12.5 x 12.5 x 6.25 cm block, three tools and
# three feature points on the top face (M = Q = 3), a dense plant (7710 nodes, m = 0.07 g,
# k = 8 N/m, D = 0.05 N s/m, sub-stepped for stability) controlled with the sparse model
# (1542 nodes, m = 0.35 g, k = 13 N/m, D = 0.13 N s/m), 0.4 mm sensor noise.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_8_dense_plant_sparse_model
seed: 1
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools:
  points: [[0.03, 0.03, 0.0625], [0.095, 0.03, 0.0625], [0.0625, 0.095, 0.0625]]
  max_speed: 0.05
  grasp_radius: 0.006   # the plant is finer than the model: a tool holds a ~1 cm patch
features:
  points: [[0.04, 0.045, 0.0625], [0.085, 0.045, 0.0625], [0.0625, 0.08, 0.0625]]
target:
  mode: offset
  offsets: [[-0.005, 0.0, 0.008], [0.005, 0.0, 0.008], [0.0, 0.005, 0.008]]
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, dt: 0.0015, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 20, converge_threshold: 0.001, converge_hold: 0.5, log_nodes_every: 5}
