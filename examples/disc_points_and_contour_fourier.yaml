# In the thesis's own conditions (no gravity, no table, an MSM plant), as Figs. 5.1-5.3.
# A mixed feature vector (chapter 5): the disc of examples/fig5_2_disc_contour_fourier_p6.yaml
# servoed by one interior point beside its contour's Fourier descriptors, s = (x_p, y_p,
# x_g, y_g, a_0, ..., b_6), dim 2 + 15 = 17 against the 6 tools' 12 DOF (under-actuated:
# the summary's max_rank is 12); the target taught as there, so it is reachable. The point
# (the disc's centre, features.points) is stacked first and is not one of the 32 contour
# points. Converged when |s - s*| is under 1 % of its first value, held 0.5 s.
# The controller is the cell's default (docs/comparison.md, "The robustness zoo"): the twin set
# on the markers, the quasi-static A, mu = 0.05 weighted by the energy (energy_weight 5), no b,
# the guarded gain rising to 6/s near the target (converges at 4.68 s; 8.43 s with the constant
# gain of before, gain_near 0; 8.4 s with fig5_2's knobs: mu = 0.01, with b, the twin open loop).
scenario: disc_points_and_contour_fourier
object: {shape: disc, radius: 0.1}
plant: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 256, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, rho: 20}
sensor: {noise: none}
tools: {points: [[0.0, 0.1, 0], [-0.0866, 0.05, 0], [-0.0866, -0.05, 0], [-0.0, -0.1, 0], [0.0866, -0.05, 0], [0.0866, 0.05, 0]], max_speed: 0.05}
features: {type: points+contour_fourier, points: [[0.0, 0.0, 0]], select: surface, count: 32, harmonics: 6}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.002, 0.013, 0], [0.008928, -0.003, 0], [-0.008392, -0.005, 0], [0.002, 0.009, 0], [0.012392, -0.005, 0], [-0.004928, -0.003, 0]]}]
  settle: 3.0
run: {duration: 10, converge_fraction: 0.01, converge_hold: 0.5}
