# In the thesis's own conditions (no gravity, an MSM plant), Figs. 4.13-4.14: one feature point
# on the semi-spherical ball's dome positioned by two arms (over-actuated: 6 tool DOF for 3
# feature coordinates), the cell of fig4_16_hemisphere_2_arms.yaml; after it has reached its
# target a third stick pushes the dome by hand, a small push at t = 2.0 s (8 mm down for 0.2 s)
# and a larger one at t = 3.0 s (16 mm for 0.3 s), unknown to the controller (perturbations with
# a start: half a sine period each, the pushed nodes held still between the two pushes). The
# feature is driven back after each. converge_hold 1000: the run goes on to the end.
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig4_14_hemisphere_1_feature_2_arms_pushed
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 1200, mass: 1.17e-4, stiffness: 9.0, damping: 0.072, dt: 0}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
fixed: {box: [[-1, -1, -1], [1, 1, 0.001]]}
tools: {points: [[-0.03, 0.0, 0.052], [0.03, 0.0, 0.052]], max_speed: 0.05, grasp_radius: 0.01}
features: {points: [[0.0, 0.02, 0.0566]]}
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
run: {duration: 6, converge_threshold: 0.002, converge_hold: 1000}
perturbations:
  - {point: [0.008, 0.032, 0.0502], amplitude: [0.0, -0.006, -0.008], start: 2.0, period: 0.4, until: 2.2}
  - {point: [-0.008, 0.032, 0.0502], amplitude: [0.0, -0.012, -0.016], start: 3.0, period: 0.6, until: 3.3}
