# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.11: the same under-actuated disc with targets taught by showing (the tools stretch
# the disc for 1 s, it settles, the feature positions become the targets): converges.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_11_disc_underactuated_taught
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0, 0.1, 0], [-0.09511, 0.0309, 0], [-0.05878, -0.0809, 0], [0.05878, -0.0809, 0], [0.09511, 0.0309, 0]], max_speed: 0.05}
features: {points: [[-0.02743, 0.07515, 0], [-0.06932, 0.03994, 0], [-0.07877, -0.01397, 0], [-0.05137, -0.06133, 0], [7e-05, -0.08, 0], [0.05148, -0.06124, 0], [0.0788, -0.01382, 0], [0.06924, 0.04006, 0], [0.02729, 0.0752, 0]]}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.006, 0.008, 0], [-0.009511, 0.00309, 0], [-0.005878, -0.00809, 0], [0.005878, -0.00809, 0], [0.009511, 0.00309, 0]]}]
  settle: 3.0
run: {duration: 15, converge_threshold: 0.001}
