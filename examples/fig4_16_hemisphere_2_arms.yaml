# In the thesis's own conditions (no gravity, an MSM plant), Figs. 4.16-4.18: the semi-spherical
# ball (radius 6 cm, its base held on the table) with two feature points on its dome positioned
# by two arms, a Viper 850 on its left and a Viper 650 on its right (thesis 4.2.1), each holding
# a 0.2 m stick whose tip grasps the dome's side, its stick leaning 45 degrees back toward its
# base. The plant is a denser MSM than the controller's model; the target is taught (reachable),
# 0.4 mm noise. Converged: every point within 2 mm for 0.5 s (the thesis's "within 2 mm in less
# than 4 s"). The same cell with kinematic tools: `--set robots.type=kinematic`; without the
# feed-forward term (Figs. 4.23-4.24): `--set controller.type=pa_no_b` (docs/robot_cell.md).
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig4_16_hemisphere_2_arms
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 1200, mass: 1.17e-4, stiffness: 9.0, damping: 0.072, dt: 0}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
fixed: {box: [[-1, -1, -1], [1, 1, 0.001]]}
tools: {points: [[-0.03, 0.0, 0.052], [0.03, 0.0, 0.052]], max_speed: 0.05, grasp_radius: 0.01}
features: {points: [[-0.012, 0.022, 0.0537], [0.012, -0.022, 0.0537]]}
target:
  mode: teach
  motions: [{duration: 1.5, velocities: [[-0.012, 0.006, 0.010], [0.012, -0.006, 0.010]]}]
  settle: 3.0
robots:
  type: viper
  max_joint_speed: 1.0
  arms:
    - {model: viper850, position: [-0.7, 0.0, 0.0], rotation: [0, 0, 0], stick: 0.2, tilt: 45}
    - {model: viper650, position: [0.7, 0.0, 0.0], rotation: [0, 0, 3.141592653589793], stick: 0.2, tilt: 45}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
