# In the thesis's own conditions (no gravity, no table, an MSM plant), as Figs. 5.7-5.9.
# Two tools shape the hemisphere by its 3D spherical Fourier descriptors (5.4), p = 1, q = 3
# (dim 24 against 6 DOF: under-actuated), of its surface points; a large deformation,
# twice the motions of fig5_4_hemisphere_spherical_fourier_2_tools.yaml, taught by moving
# the tools and letting the object settle, and a perturbation: a dome
# point pushed and released during the first 2 s (the thesis's hand on the object). The
# base is held (the real cell's table). The two tools are symmetric about the polar axis
# through the centroid, so nodes lie on it, where the azimuth is undefined: the nodes within
# 8 degrees of it are left out (features.polar_margin). Converged when |s - s*| is under 3 %
# of its first value, held 0.5 s; A_s from the quasi-static A.
# The controller as recorded for this figure (the twin's quasi-static A every period, its first order within a 10 % residual, mu = 0.01, with b, the
# twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig5_7_hemisphere_spherical_fourier_2_tools_large
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, quasi_static: true, quasi_static_refresh: 1, quasi_static_tolerance: 0.1, pinv_damping: 0.01, feedforward: true}
perception: {projection: 0}
sensor: {noise: none}
fixed: {box: [[-1, -1, -1], [1, 1, 0.001]]}
tools: {points: [[0.046, 0.0, 0.0386], [-0.046, 0.0, 0.0386]], max_speed: 0.05}
features: {type: spherical_fourier, select: surface, harmonics: 1, harmonics_phi: 3, polar_margin: 8}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.024, 0.0, 0.012], [-0.012, 0.008, -0.016]]}]
  settle: 3.0
perturbations: [{point: [0.0, 0.03, 0.05], amplitude: [0.0, 0.0, -0.004], period: 2.0, until: 2.0}]
run: {duration: 10, converge_fraction: 0.03, converge_hold: 0.5}
