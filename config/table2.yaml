# Table 2 of Karjalainen & Salo (2004) at the paper's own settings: N = 500, omega0/Omega = 400, dT = 0.001
# orbits, R_grav = 30 m, 50 orbits (1000 for tau <= 0.1), 20 seeds, the transitions located to 1000 km.
#   snakemake --configfile config/table2.yaml -n        # the plan (its coarse pass; refinement rounds follow)
#   snakemake --configfile config/table2.yaml --cores 2 results/onsets/standard.csv   # one row, the standard
# Two things make it affordable on a workstation (docs/table2.md):
# - runs stop once their accretion is confirmed (run.stop_when_accreted): Table 2 and Fig. 11 read only
#   whether and when a run first accretes, and an accreting layer is the expensive one;
# - distances are refined only where the outcome changes (a_km: coarse + resolution, ringsim.survey.refine): a coarse
#   grid every 8000 km, then bisection of every bracket where "some seed accretes" or "every seed accretes"
#   changes, in 3 rounds, to 1000 km.
# Fast stepping has been shown to give paper stepping's accretion outcomes for the standard case only (ringsim
# validate-fast at 140 000 and 146 000 km, docs/performance.md): the standard case runs fast, every other row in
# the paper's own stepping until it is validated too. Every other setting is the paper's.
survey: table2
label: Table 2 at paper fidelity
reduced: ""
seeds: 20
scene: {stepping: paper}     # the paper's standard scene (Scene.standard()) in the paper's stepping
run:
  orbits: 50
  discard: null              # 10 orbits (16 for tau <= 0.1)
  stop_when_accreted: true
a_km:
  coarse: {start: 120000, stop: 160000, step: 8000}
  resolution: 1000
bootstrap: {samples: 2000, confidence: 0.68, seed: 1}
steady_state: {a_km: 130000}

experiments:
  standard:
    description: the standard case (Bridges eps_n(v_n), no friction, identical 1 m particles, tau = 0.25)
    set: {stepping: fast}    # validated; the standard value of each experiment below shares these runs
  restitution:
    description: constant coefficients of restitution against the Bridges et al. law
    dim: eps_n
    values:
      - {label: "0.1", set: {impacts.restitution: constant, impacts.eps_n: 0.1}}
      - {label: "0.5", set: {impacts.restitution: constant, impacts.eps_n: 0.5}}
      - {label: bridges, set: {impacts.restitution: bridges, stepping: fast}}
  friction:
    description: surface friction with particle spins
    dim: k_f
    values:
      - {label: "0", set: {friction.law: none, stepping: fast}}
      - {label: "0.01", set: {friction.law: coulomb, friction.k_f: 0.01}}
      - {label: "0.05", set: {friction.law: coulomb, friction.k_f: 0.05}}
      - {label: "0.1", set: {friction.law: coulomb, friction.k_f: 0.1}}
      - {label: "0.5", set: {friction.law: coulomb, friction.k_f: 0.5}}
  sizes:
    description: identical 1 m particles against the power law dN/dr ~ r^-3 on 0.5-5 m (eq. 22)
    dim: sizes
    values:
      - {label: identical, set: {stepping: fast}}
      - label: power_law
        set: {sizes.law: power_law, sizes.r_min: 0.5, sizes.r_max: 5.0, sizes.q: 3.0, gravity.r_grav: 35.0}
        a_km: {coarse: {start: 110000, stop: 150000, step: 8000}, resolution: 1000}
  optical_depth:
    description: >-
      dynamical optical depth (Sigma = 60-900 kg m^-2); tau <= 0.1 runs 1000 orbits; q_H scaled with tau; N as the
      paper's Table 3 L/lambda_cr implies (a box of 79 m for tau <= 0.5, N = 2500 at 0.75; docs/table2.md)
    dim: tau
    values:
      - {label: "0.05", set: {tau: 0.05, n_particles: 100}, q_H: 2.0, run: {orbits: 1000}}
      - {label: "0.1", set: {tau: 0.1, n_particles: 200}, q_H: 3.5, run: {orbits: 1000}}
      - {label: "0.25", set: {tau: 0.25, stepping: fast}, q_H: 5.0}
      - {label: "0.5", set: {tau: 0.5, n_particles: 1000}, q_H: 8.0}
      - {label: "0.75", set: {tau: 0.75, n_particles: 2500, gravity.r_grav: 40.0}, q_H: 13.0}
    timeseries: [H_q]
