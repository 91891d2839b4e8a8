# Table 4.1, case S-N, as the thesis's real cell ran it (4.2): the feature point from the
# cameras' colour images (examples/table4_1_S-N_rgbd.yaml: a red marker found with vpDot2 in
# two simulated RGB-D cameras, lifted by their depth), and the twin tracked on the clouds of
# the same frames (examples/table4_1_S-N_cloud.yaml's tracking: constraint forces (4.7) with
# an integral part), not set on the marker. perception.type A+B: the features read A, the
# twin is corrected by B (docs/perception.md). The controller is the cell's default.
scenario: table4_1_S-N_rgbd_clouds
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
perception: {type: image_markers+cloud, gain: 4, integral: 0.5}
run: {duration: 20}
