# In the thesis's own conditions (no gravity, no table, an MSM plant), as Figs. 4.16-4.19:
# two features positioned by two arms, a Viper 850 on the block's left and a Viper 650 on
# its right (thesis 4.2.1), each holding a 0.2 m stick whose tip grasps the top face. The
# controller's tool velocities (camera frame) go to each arm's base through cMf, to joint
# velocities through the tip's Jacobian, limited to robots.max_joint_speed and the joint
# limits; the object moves with the tips' real motion. The first joints are solved so that
# each tip is on its tool point with its stick leaning 45 degrees back toward its base (the
# flanges apart; the arm-side safety watches the clearance between the arms, the joint
# limits and the singularities with its defaults). The target is taught (reachable). The
# same cell with kinematic tools: `--set robots.type=kinematic` (docs/robot_cell.md).
# The controller as the thesis ran it (its law (3.70): one-period A and b, the Moore-Penrose
# inverse, the twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig4_16_block_2_arms
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant: {nodes: 7710, mass: 7.0e-5, stiffness: 8, damping: 0.05, dt: 0}
model: {nodes: 1542, mass: 3.5e-4, stiffness: 13, damping: 0.13}
tools: {points: [[0.03, 0.0625, 0.0625], [0.095, 0.0625, 0.0625]], max_speed: 0.05, grasp_radius: 0.006}
features: {points: [[0.045, 0.05, 0.0625], [0.08, 0.075, 0.0625]]}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[-0.004, 0.003, 0.008], [0.004, -0.003, 0.006]]}]
  settle: 3.0
robots:
  type: viper
  max_joint_speed: 1.0
  arms:
    - {model: viper850, position: [-0.65, 0.0625, 0.0], rotation: [0, 0, 0], stick: 0.2, tilt: 45}
    - {model: viper650, position: [0.775, 0.0625, 0.0], rotation: [0, 0, 3.141592653589793], stick: 0.2, tilt: 45}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, feedforward: true, quasi_static: false, pinv_damping: 0}
perception: {projection: 0}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10}
