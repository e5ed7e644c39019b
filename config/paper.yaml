# The full survey of Karjalainen & Salo (2004): the paper's grids (its Sections 4-5), 20 seeds per point,
# 50 orbits (1000 for tau <= 0.1), distances every 1000 km. Thousands of runs: meant for a cluster
#   snakemake --configfile config/paper.yaml --workflow-profile workflow/profiles/slurm
# Each experiment's distance range is narrowed to where its transition lies (Tables 1-2 of the paper).
survey: paper
label: paper survey
reduced: ""
seeds: 20
scene: {}                    # the paper's standard scene: N = 500, r = 1 m, rho = 900 kg m^-3, tau = 0.25,
                             # Bridges eps_n(v_n), k_f = 0, dT = 0.001 orbits, omega0/Omega = 400, R_grav = 30 m
run:
  orbits: 50
  discard: null              # 10 orbits (16 for tau <= 0.1)
a_km: {start: 120000, stop: 150000, step: 1000}
bootstrap: {samples: 2000, confidence: 0.68, seed: 1}
steady_state: {a_km: 130000}
bench:
  orbits: 0.2
  repeats: 5
  accuracy:                      # the study's full size: ~5 minutes of one core
    size: full
    orbits: 0.2
    repeats: 5
    samples: 20
    speeds: [0.0002, 0.0005, 0.001, 0.002, 0.005]
    energy_orbits: 10.0
    aggregate_orbits: 3.0
snapshot_figures: {seed: 1}

experiments:
  standard:
    description: the standard case; detection methods 1-3 compared (Fig. 3) and the Renyi grid and exponent (Fig. 4)
  omega0:
    description: spring constant of the impact model
    dim: omega0_over_omega
    parameter: impacts.omega0_over_omega
    values:
      # at omega0/Omega = 100 the fastest impacts of a collapsing wake overlap ~0.2 of r_i + r_j (v/omega0)
      - {label: "100", set: {impacts.omega0_over_omega: 100}, run: {max_overlap: 0.4}}
      - 200
      - 400
      - 800
      - 1600
      - 3200
    a_km: {start: 128000, stop: 150000, step: 1000}
  gravity_dt:
    description: interval of the gravity updates, linear expansion (eq. 21)
    dim: dt_orbits
    parameter: gravity.dt_orbits
    values: [0.001, 0.005]
    a_km: {start: 128000, stop: 150000, step: 1000}
  particles:
    description: number of particles at fixed tau (L grows as sqrt(N)); R_grav and q_H scaled with N
    dim: n_particles
    values:
      - {label: "500", set: {n_particles: 500, gravity.r_grav: 30.0}, q_H: 5.0}
      - {label: "1000", set: {n_particles: 1000, gravity.r_grav: 40.0}, q_H: 6.5}
      - {label: "2000", set: {n_particles: 2000, gravity.r_grav: 50.0}, q_H: 7.5}
      - {label: "5000", set: {n_particles: 5000, gravity.r_grav: 70.0}, q_H: 9.0}
    a_km: {start: 128000, stop: 150000, step: 1000}
  restitution:
    description: constant coefficients of restitution against the Bridges et al. law
    dim: eps_n
    values:
      - {label: "0.1", set: {impacts.restitution: constant, impacts.eps_n: 0.1}}
      - {label: "0.5", set: {impacts.restitution: constant, impacts.eps_n: 0.5}}
      - {label: bridges, set: {impacts.restitution: bridges}}
  friction:
    description: surface friction with particle spins
    dim: k_f
    values:
      - {label: "0", set: {friction.law: none}}
      - {label: "0.01", set: {friction.law: coulomb, friction.k_f: 0.01}}
      - {label: "0.05", set: {friction.law: coulomb, friction.k_f: 0.05}}
      - {label: "0.1", set: {friction.law: coulomb, friction.k_f: 0.1}}
      - {label: "0.5", set: {friction.law: coulomb, friction.k_f: 0.5}}
  sizes:
    description: identical 1 m particles against the power law dN/dr ~ r^-3 on 0.5-5 m (eq. 22)
    dim: sizes
    values:
      - {label: identical, set: {}}
      - label: power_law
        set: {sizes.law: power_law, sizes.r_min: 0.5, sizes.r_max: 5.0, sizes.q: 3.0, gravity.r_grav: 35.0}
    a_km: {start: 115000, stop: 150000, step: 1000}
  optical_depth:
    description: >-
      dynamical optical depth (Sigma = 60-900 kg m^-2); tau <= 0.1 runs 1000 orbits; q_H scaled with tau; N as the
      paper's Table 3 L/lambda_cr implies (a box of 79 m for tau <= 0.5, N = 2500 at 0.75; docs/table2.md)
    dim: tau
    values:
      - {label: "0.05", set: {tau: 0.05, n_particles: 100}, q_H: 2.0, run: {orbits: 1000}}
      - {label: "0.1", set: {tau: 0.1, n_particles: 200}, q_H: 3.5, run: {orbits: 1000}}
      - {label: "0.25", set: {tau: 0.25}, q_H: 5.0}
      - {label: "0.5", set: {tau: 0.5, n_particles: 1000}, q_H: 8.0}
      - {label: "0.75", set: {tau: 0.75, n_particles: 2500, gravity.r_grav: 40.0}, q_H: 13.0}
    a_km: {start: 125000, stop: 155000, step: 1000}
    timeseries: [H_q]
  density:
    description: >-
      rho = 450 kg m^-3 with r = 2 m (L and R_grav scaled) against rho = 900, r = 1 m, compared at equal r_p
      (Fig. 6); the rho = 450 series covers the same r_p range, at a larger distance (eq. 28)
    dim: rho_eps
    values:
      - {label: "900_bridges", set: {}}
      - label: "450_bridges"
        set: {density: 450.0, sizes.radius: 2.0, gravity.r_grav: 60.0}
        a_km: {start: 151000, stop: 189000, step: 1000}
      - {label: "900_0.5", set: {impacts.restitution: constant, impacts.eps_n: 0.5}}
      - label: "450_0.5"
        set: {density: 450.0, sizes.radius: 2.0, gravity.r_grav: 60.0, impacts.restitution: constant, impacts.eps_n: 0.5}
        a_km: {start: 151000, stop: 189000, step: 1000}
  aggregates:
    description: aggregates with friction k_f = 0.1 followed for 100 orbits; spin and shape against r_p (Fig. 12)
    set: {friction.law: coulomb, friction.k_f: 0.1}
    run: {orbits: 100}
    a_km: [137000, 140000, 145000, 150000, 160000, 170000, 180000, 190000, 200000]
    seeds: 3
  gravity_method:
    description: constant against linear gravity expansion (Appendix A) at 140 000 km with k_f = 0.1 (Fig. 13)
    dim: method
    values:
      - {label: constant_0.001, set: {gravity.expansion: constant, gravity.dt_orbits: 0.001}}
      - {label: constant_0.005, set: {gravity.expansion: constant, gravity.dt_orbits: 0.005}}
      - {label: linear_0.0025, set: {gravity.expansion: linear, gravity.dt_orbits: 0.0025}}
      - {label: linear_0.005, set: {gravity.expansion: linear, gravity.dt_orbits: 0.005}}
    set: {friction.law: coulomb, friction.k_f: 0.1}
    run: {orbits: 100}
    a_km: [140000]
    seeds: 1
  # The numerical knobs of the accuracy-versus-cost study that no experiment above varies, each value's accretion
  # outcome against the knob's most accurate value (the report's accuracy section), where accretion begins
  steps_per_impact:
    description: RK4 steps per impact duration pi/omega0 (the contact time step)
    dim: steps_per_impact
    parameter: steps_per_impact
    values: [10, 25, 50, 100]
    a_km: {start: 130000, stop: 150000, step: 2000}
  stepping:
    description: fast mode (free particles in one exact step per gravity interval) against paper mode
    dim: stepping
    parameter: stepping
    values: [fast, paper]
    a_km: {start: 130000, stop: 150000, step: 2000}
  integrator:
    description: >-
      contact integrator: RK4 split at damped contact onsets, whole steps with the onsets caught up at their end,
      plain RK4
    dim: integrator
    parameter: integrator
    values: [rk4_split, rk4_onset, rk4]
    a_km: {start: 130000, stop: 150000, step: 2000}
  gravity_expansion:
    description: linear against constant gravity force during each gravity interval (eq. 21)
    dim: expansion
    parameter: gravity.expansion
    values: [linear, constant]
    a_km: {start: 130000, stop: 150000, step: 2000}
  gravity_precision:
    description: gravity's pair terms in double or in single precision (mixed)
    dim: precision
    parameter: gravity.precision
    values: [double, mixed]
    a_km: {start: 130000, stop: 150000, step: 2000}
  snapshots:
    description: N = 5000 in a 250 m box (Figs. 1, 2, 5)
    set: {n_particles: 5000, gravity.r_grav: 70.0}
    a_km: [130000, 145000]
    seeds: 1
