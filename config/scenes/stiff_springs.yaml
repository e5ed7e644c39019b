# Stiff springs: the paper's standard scene (Scene.standard(): N = 500 identical 1 m particles, tau = 0.25,
# a = 130 000 km, Bridges et al. restitution, gravity with R_grav = 30 m and the linear expansion) with the
# stiffest spring of the paper's Fig. 7a, omega0/Omega = 3200 (impact duration ~ 10 s, near physical).
# The RK4 step is scaled with it (steps_per_impact = 50 as always), so one orbit costs 8x the steps of the
# standard omega0/Omega = 400: 320 000 steps per orbit.
# Checks in tests/test_hard_contacts.py (realised eps_n, energy bookkeeping at 3200 against 400).
# Run: ringsim run --scene config/scenes/stiff_springs.yaml --orbits 2 -o stiff_springs.nc
impacts:
  omega0_over_omega: 3200.0
