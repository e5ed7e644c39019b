# Strong dissipation: the paper's standard scene (Scene.standard(): N = 500 identical 1 m particles,
# tau = 0.25, a = 130 000 km, omega0/Omega = 400, gravity with R_grav = 30 m and the linear expansion) with a
# constant coefficient of restitution eps_n = 0.1 (the paper's "increased dissipation" case, which moves
# accretion inward by about 5000 km). eps_n < e^-2 needs an over-damped dashpot, whose clipped force must
# never pull the particles together; gravitationally bound pairs come to rest with the residual overlap of
# eq. (29). Checks in tests/test_hard_contacts.py (no attraction, resting pair over 20 orbits).
# Run: ringsim run --scene config/scenes/strong_dissipation.yaml --orbits 10 -o strong_dissipation.nc
impacts:
  restitution: constant
  eps_n: 0.1
