scene:
  n_particles: 200
  gravity.r_grav: 20.0
  impacts.omega0_over_omega: 100
bootstrap:
  samples: 1000
  confidence: 0.68
  seed: 1
steady_state:
  a_km: 130000
survey: table2
seeds: 10
run:
  orbits: 8
  discard: 2
  max_overlap: 0.45
  stop_when_accreted: true
experiments:
  standard:
    description: the standard case; detection methods 1-3 compared (Fig. 3) and the
      Renyi grid and exponent (Fig. 4)
  restitution:
    description: constant coefficients of restitution against the Bridges et al. law
    dim: eps_n
    values:
    - label: bridges
      set:
        impacts.restitution: bridges
  friction:
    description: surface friction with particle spins
    dim: k_f
    values:
    - label: '0'
      set:
        friction.law: none
  sizes:
    description: 'identical 1 m particles against the power law dN/dr ~ r^-3 on 0.5-5
      m (eq. 22), both at omega0/Omega = 200: at 100 the fastest impacts of 0.5 m
      particles would overlap more than half their radii'
    dim: sizes
    set:
      impacts.omega0_over_omega: 200
    values:
    - label: identical
      set: {}
  optical_depth:
    description: dynamical optical depth; tau = 0.1 runs 1.5 times as long; q_H scaled
      with tau as in the paper
    dim: tau
    values:
    - label: '0.25'
      set:
        tau: 0.25
      q_H: 5.0
label: quick fidelity, adaptive to 1000 km
reduced: quick fidelity (N = 200, omega0/Omega = 100, 8 orbits), 10 seeds
a_km:
  coarse:
    start: 130000
    stop: 170000
    step: 8000
  resolution: 1000
