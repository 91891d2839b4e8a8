# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Fig. 3.10: under-actuated planar disc (256 nodes), M = 5 tools on the rim, Q = 9 feature
# points, arbitrary targets: the error ends in a non-zero local minimum.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig3_10_disc_underactuated_arbitrary
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0, 0.1, 0], [-0.09511, 0.0309, 0], [-0.05878, -0.0809, 0], [0.05878, -0.0809, 0], [0.09511, 0.0309, 0]], max_speed: 0.05}
features: {points: [[-0.02743, 0.07515, 0], [-0.06932, 0.03994, 0], [-0.07877, -0.01397, 0], [-0.05137, -0.06133, 0], [7e-05, -0.08, 0], [0.05148, -0.06124, 0], [0.0788, -0.01382, 0], [0.06924, 0.04006, 0], [0.02729, 0.0752, 0]]}
target: {mode: offset, offsets: [[0.00351033, 0.00336588, 0], [-0.002354, -0.000630983, 0], [-0.00290373, -0.00252507, 0], [0.00310226, 0.00399577, 0], [0.00210431, -0.0027995, 0], [-0.00364452, -0.000265288, 0], [-0.00116516, 0.00315301, 0], [0.00394477, -0.00393626, 0], [0.000148634, 0.00209226, 0]]}
run: {duration: 15, converge_threshold: 0.001}
