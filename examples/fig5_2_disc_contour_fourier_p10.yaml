# In the thesis's own conditions (no gravity, no table, an MSM plant) to reproduce its figure.
# Figs. 5.1-5.3: shape servoing of a planar disc (256 nodes) by its contour's Fourier
# descriptors (5.13), p_c = 10 harmonics (dim s = 23), with M = 6 tools spread around
# its rim (12 DOF) and w_c = 32 contour points; the desired contour taught by moving the
# tools (alternately out and in, and a little sideways) and letting the disc settle, so it
# is reachable. Converged when |s - s*| is under 1 % of its first value, held 0.5 s.
# A_s is (ds/dx) times the twin's quasi-static A (controller.quasi_static; docs/numerics.md):
# with the thesis's one-period A the contour points between the tools barely move within a
# period (smallest singular value of A_s 1.6e-3), the commands saturate, the contour folds
# and the run stops at 1 s (docs/shape_servoing.md).
# The controller as recorded for this figure (the twin's quasi-static A every period, its first order within a 10 % residual, mu = 0.01, with b, the
# twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig5_2_disc_contour_fourier_p10
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, quasi_static: true, quasi_static_refresh: 1, quasi_static_tolerance: 0.1, pinv_damping: 0.01, feedforward: true}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0.0, 0.1, 0], [-0.0866, 0.05, 0], [-0.0866, -0.05, 0], [-0.0, -0.1, 0], [0.0866, -0.05, 0], [0.0866, 0.05, 0]], max_speed: 0.05}
features: {type: contour_fourier, select: surface, count: 32, harmonics: 10}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.002, 0.013, 0], [0.008928, -0.003, 0], [-0.008392, -0.005, 0], [0.002, 0.009, 0], [0.012392, -0.005, 0], [-0.004928, -0.003, 0]]}]
  settle: 3.0
run: {duration: 10, converge_fraction: 0.01, converge_hold: 0.5}
