# Table 4.1, case S-N, closed on two simulated RGB-D cameras alone, as the thesis's real cell
# measured its feature point (4.2): a red marker disc (5 mm) painted on the block at the
# feature point, found in each camera's colour image (ViSP's vpDot2), lifted to 3D by the
# registered depth (noise 0.003 z^2), fused over the cameras; the twin put on the found
# marker (perception.projection, the cell's default). No true position reaches perception
# or the controller. The same cell on simulated markers: examples/table4_1_S-N.yaml; on
# clouds: examples/table4_1_S-N_cloud.yaml; all of them: msmpy study perception,
# docs/perception.md. The controller is the cell's default (docs/comparison.md).
scenario: table4_1_S-N_rgbd
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools: {points: [[0.095, 0.0625, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.08, 0.0625, 0.0625]]}
fixed: {box: [[0.0, 0.0, 0.0], [0.001, 0.125, 0.0625]]}
target: {mode: offset, offsets: [[0.008, 0.005, -0.003]]}
sensor:
  type: rgbd
  cameras:
    - {position: [0.0625, -0.35, 0.5], look_at: [0.0625, 0.0625, 0.03]}
    - {position: [0.5, 0.0625, 0.45], look_at: [0.0625, 0.0625, 0.03]}
perception: {type: image_markers}
run: {duration: 20}
