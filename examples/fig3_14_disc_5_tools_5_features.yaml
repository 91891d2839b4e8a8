# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.14: disc, Q = 5 features expanded by 4 mm with M = 5 tools: converges; more tools
# give less stretch (compare max_stretch_ratio of the 5- and 9-tool runs).
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_14_disc_5_tools_5_features
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, pinv_damping: 0.005, feedforward: true, quasi_static: false}  # see fig3_13
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0, 0.1, 0], [-0.09511, 0.0309, 0], [-0.05878, -0.0809, 0], [0.05878, -0.0809, 0], [0.09511, 0.0309, 0]], max_speed: 0.05}
features: {points: [[-0.01689, 0.08331, 0], [-0.08445, 0.00968, 0], [-0.0353, -0.07732, 0], [0.06263, -0.05747, 0], [0.07401, 0.0418, 0]]}
target: {mode: offset, offsets: [[-0.000794824, 0.00392047, 0], [-0.00397412, 0.000455529, 0], [-0.00166118, -0.00363859, 0], [0.00294729, -0.00270447, 0], [0.00348282, 0.00196706, 0]]}
run: {duration: 15}
