# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure;
# the honest world of a FEM plant under gravity on a table is examples/fem_block_*.yaml.
# Table 4.1 in simulation, case L-N: one feature point, one tool near (1.5 cm), a large (27 mm, 22 %)
# deformation; the block held on its x = 0 face (as the Viper 650 held the real one).
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: table4_1_L-N
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools: {points: [[0.095, 0.0625, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.08, 0.0625, 0.0625]]}
fixed: {box: [[0.0, 0.0, 0.0], [0.001, 0.125, 0.0625]]}
target: {mode: offset, offsets: [[0.02, -0.017, 0.006]]}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, kp: 1.0, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 20}
