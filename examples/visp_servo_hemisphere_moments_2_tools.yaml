# In the thesis's own conditions (no gravity, no table, an MSM plant), as Figs. 5.13-5.15.
# The hemisphere of examples/fig5_14_hemisphere_moments_2_tools.yaml driven through ViSP's
# vpServo: the 3D moments s (dim 11) and their interaction matrix A_s = (ds/dx) A (the
# twin's quasi-static A) are a vpGenericFeature, and vpServo's control law
# v = -lambda A_s^+ (s - s*) gives the two tools' velocities (6 DOF: vpServo's velocity
# screw). vpServo has no feed-forward term and inverts by the Moore-Penrose pseudo-inverse:
# controller.feedforward false and pinv_damping 0 (the PA example uses 0.01).
# Needs msm_cell or msmpy built with ViSP (scripts/setup.sh does).
# The twin open loop as the thesis ran it (perception.projection 0), set here: the cell's
# defaults are the robustness zoo's (docs/comparison.md).
scenario: visp_servo_hemisphere_moments_2_tools
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: visp_servo, gain: 0.9, rho: 20, quasi_static: true, quasi_static_refresh: 1, quasi_static_tolerance: 0.1, pinv_damping: 0, feedforward: false}
perception: {projection: 0}
sensor: {noise: none}
fixed: {box: [[-1, -1, -1], [1, 1, 0.001]]}
tools: {points: [[0.046, 0.0, 0.0386], [-0.046, 0.0, 0.0386]], max_speed: 0.05}
features: {type: moments, select: surface}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.012, 0.0, 0.006], [-0.006, 0.004, -0.008]]}]
  settle: 3.0
run: {duration: 10, converge_fraction: 0.05, converge_hold: 0.5}
