# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure.
# Figs. 5.13-5.15 (there a real foam; here the thesis's simulated conditions): shape servoing of a hemisphere by the 3D moments of all its surface
# points (5.25: centroid, r1, r2, the principal axis lengths, theta-u of R R*^T; dim 11)
# with M = 2 tools (6 DOF: under-actuated, the error ends in a local minimum); the
# desired surface taught by moving the tools and letting the object settle. A_s is (ds/dx)
# times the twin's quasi-static A, as the contour examples (docs/shape_servoing.md: the
# thesis's one-period A converges here too, faster, to a surface farther from the target). Converged, as
# the thesis, when |s - s*| is under 5 % of its first value (held 0.5 s). The base is held
# (the object on the real cell's table): free, the object turns about the line through the
# two tools, which their translations cannot control, and the run diverges.
# The controller as recorded for this figure (the twin's quasi-static A every period, its first order within a 10 % residual, mu = 0.01, with b, the
# twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig5_14_hemisphere_moments_2_tools
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, quasi_static: true, quasi_static_refresh: 1, quasi_static_tolerance: 0.1, pinv_damping: 0.01, feedforward: true}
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
