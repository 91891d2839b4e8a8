# Table 4.1, case S-N, closed on two RGB-D cameras' clouds and the texture of their colour
# images, no marker: the twin tracked on the clouds (constraint forces (4.7) with an integral
# part, as examples/table4_1_S-N_cloud.yaml) and on 150 corners of the object's texture per
# camera followed by KLT (vpKltOpencv), each anchored on the twin's surface where it is first
# seen and pulling it along the surface too, which depth alone does not see. The controller
# reads the twin's feature point moved by the tracks near it (perception.texture_radius). The
# controller is the cell's default but for its gain, held constant (gain_near: 0): the tracks
# pull the twin with a lag, and with the default's rise near the target the tools outrun it
# (converged at 0.78 s on what it reads, the true point 2.49 mm off; constant: 1.98 s, 1.42 mm;
# docs/comparison.md, "A gain that rises near the target"). All cells: msmpy study perception
# --cells '*_rgbd_texture' (docs/perception.md).
scenario: table4_1_S-N_texture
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
perception: {type: cloud, gain: 4, integral: 0.5, texture_points: 150}
controller: {gain_near: 0}
run: {duration: 20}
