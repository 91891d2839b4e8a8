# Table 4.1, case S-N, closed on point clouds alone (thesis 4.1.3): two simulated RGB-D
# cameras (640 x 480, depth noise 0.003 z^2) see the block; the twin is tracked on their
# clouds (constraint forces (4.7) with an integral part) and the controller reads the twin's
# feature node. No marker reaches perception or the controller (the same cell on markers:
# examples/table4_1_S-N.yaml; both, and the other cells: msmpy study perception,
# docs/perception.md).
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse), set here as in its marker twin: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: table4_1_S-N_cloud
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools: {points: [[0.095, 0.0625, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.08, 0.0625, 0.0625]]}
fixed: {box: [[0.0, 0.0, 0.0], [0.001, 0.125, 0.0625]]}
target: {mode: offset, offsets: [[0.008, 0.005, -0.003]]}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, kp: 1.0, feedforward: true, quasi_static: false, pinv_damping: 0}
sensor:
  type: depth
  cameras:
    - {position: [0.0625, -0.35, 0.5], look_at: [0.0625, 0.0625, 0.03]}
    - {position: [0.5, 0.0625, 0.45], look_at: [0.0625, 0.0625, 0.03]}
perception: {type: cloud, gain: 4, integral: 0.5}
run: {duration: 20}
