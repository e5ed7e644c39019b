# Dense packing: the paper's standard scene (Scene.standard(): N = 500 identical 1 m particles, rho = 900 kg/m^3,
# a = 130 000 km, Bridges et al. restitution, omega0/Omega = 400, linear gravity expansion, dT = 0.001 orbits) at
# a dynamical optical depth tau = 0.75 (issue case 5): a layer three times denser than the standard one, where the
# whole box collapses into one aggregate and shears apart again, with hundreds of simultaneous contacts.
# The box is smaller, L = sqrt(500 pi / 0.75) = 45.76 m with D_clump = 18.82 m, so eq. (11),
# D_clump < R_grav < min(L/2, L - D_clump) = 22.88 m, needs R_grav = 21 m instead of the standard 30 m
# (check: Scene.from_dict(...).derived raises otherwise; a different N or tau needs a new R_grav).
# Checks in tests/test_hard_stability.py (N = 200 for 5 orbits by default; this scene for 5 orbits with --long).
# Run: ringsim run --scene config/scenes/dense_packing.yaml --orbits 5 -o dense_packing.nc
tau: 0.75
gravity:
  r_grav: 21.0
