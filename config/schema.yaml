$schema: "https://json-schema.org/draft/2020-12/schema"
title: ringsim survey configuration
description: >-
  One survey of the paper's experiments (Karjalainen & Salo 2004): the standard scene,
  the run settings, the distance grid, and for every experiment the values it varies. config/config.yaml is
  the quick survey, config/paper.yaml the full one. The Snakefile validates a configuration against this
  schema, then builds and checks every run's scene, before any job is planned.
type: object
additionalProperties: false
required: [survey, label, reduced, seeds, scene, run, a_km, experiments]

$defs:
  dotted_overrides:
    description: >-
      Scene parameters by dotted key (e.g. friction.k_f: 0.1), applied on top of ringsim's Scene.standard();
      docs/parameters.md lists every key. The keys allowed are filled in from the core's parameter table when a
      configuration is validated (ringsim.survey.plan), so this file does not repeat them.
    type: object
    additionalProperties: {type: [number, string, boolean, "null"]}
    default: {}
  distances:
    description: >-
      Distances from Saturn's centre in km (integers, used in the run paths as a_km~<value>): a fixed grid (a
      list, or a range {start, stop, step} with both ends included), or {coarse: <fixed grid>, resolution: km}:
      the coarse grid first, then distances added by bisection wherever the accretion outcome changes until each
      such bracket is at most `resolution` wide (ringsim.survey.refine)
    oneOf:
      - $ref: "#/$defs/distance_list"
      - $ref: "#/$defs/distance_range"
      - type: object
        additionalProperties: false
        required: [coarse, resolution]
        properties:
          coarse:
            description: the coarse grid, run first
            oneOf: [{$ref: "#/$defs/distance_list"}, {$ref: "#/$defs/distance_range"}]
          resolution:
            type: integer
            minimum: 1
            maximum: 100000
            description: "width (km) at which a bracket of the accretion transitions stops being refined (the paper: 1000)"
  distance_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 60000, maximum: 1000000}
  distance_range:
    type: object
    additionalProperties: false
    required: [start, stop, step]
    properties:
      start: {type: integer, minimum: 60000, maximum: 1000000, description: "first distance, km"}
      stop: {type: integer, minimum: 60000, maximum: 1000000, description: "last distance (included), km"}
      step: {type: integer, minimum: 1, maximum: 100000, description: "spacing, km"}
  run_settings:
    description: >-
      Settings of ringsim.run.runner.RunSettings for the runs (times in orbital periods). Given at the top level, for an
      experiment or for one value; the more specific wins.
    type: object
    additionalProperties: false
    default: {}
    properties:
      orbits: {type: number, exclusiveMinimum: 0, maximum: 100000, description: orbital periods simulated per run, default: 50}
      discard:
        type: [number, "null"]
        minimum: 0
        description: orbits the accretion analysis discards; null = 10 (16 for tau <= 0.1)
        default: null
      sample_every: {type: number, exclusiveMinimum: 0, maximum: 10, description: orbits between diagnostics samples, default: 0.1}
      snapshot_every: {type: number, exclusiveMinimum: 0, maximum: 1000, description: orbits between particle snapshots, default: 2.0}
      checkpoint_every: {type: number, minimum: 0, maximum: 100000, description: orbits between checkpoints (0 none), default: 5.0}
      n_min: {type: integer, minimum: 2, maximum: 100000, description: members of a clump, default: 20}
      link_fraction: {type: number, minimum: 0, exclusiveMaximum: 1, description: "clump link: gap < this × (r_i + r_j)", default: 0.05}
      max_overlap: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "stop a run beyond this overlap ξ/(r_i + r_j)", default: 0.25}
      audit: {type: boolean, description: "fast mode: count the contacts its gap test missed (counter_missed_contacts in each run file; about twice the time)", default: false}
      stop_when_accreted: {type: boolean, description: "end a run once its accretion is confirmed (a clump kept 2 orbits after the discarded start): accreted_2, T_acc, N_acc as in the whole run; accreted_8, methods 2-3 and steady-state means not measured. For onset surveys (Table 2, Fig. 11), not for experiments whose figures need the whole run", default: false}
  value:
    description: >-
      One value of an experiment: a number or word set on the experiment's `parameter`, or a mapping with its
      own label and scene overrides.
    oneOf:
      - type: [number, string]
      - type: object
        additionalProperties: false
        required: [label, set]
        properties:
          label:
            type: string
            pattern: "^[A-Za-z0-9._+-]+$"
            description: the value's name in run paths (<dim>~<label>), datasets and tables
          set: {$ref: "#/$defs/dotted_overrides"}
          run: {$ref: "#/$defs/run_settings"}
          a_km: {$ref: "#/$defs/distances"}
          q_H:
            type: number
            exclusiveMinimum: 1
            maximum: 100
            description: Renyi exponent of method 3 for this value (the paper scales it with N and tau)
  experiment:
    type: object
    additionalProperties: false
    properties:
      description: {type: string, description: "what the experiment shows, printed in the report"}
      dim:
        type: string
        pattern: "^[a-z][a-z0-9_]*$"
        description: name of the varied quantity in run paths (<dim>~<value>) and in the datasets
      parameter:
        type: string
        description: >-
          dotted scene key that plain values set (e.g. impacts.omega0_over_omega; one of docs/parameters.md, filled
          in from the core's parameter table when validated)
      values:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/value"}
        description: the values the experiment varies; leave out for a single series (standard, aggregates, snapshots)
      set: {$ref: "#/$defs/dotted_overrides"}
      run: {$ref: "#/$defs/run_settings"}
      a_km: {$ref: "#/$defs/distances"}
      seeds: {type: integer, minimum: 1, maximum: 1000, description: seeds per point (default the top-level seeds)}
      q_H: {type: number, exclusiveMinimum: 1, maximum: 100, description: Renyi exponent of method 3, default: 5.0}
      timeseries:
        type: array
        items: {type: string, pattern: "^[a-zA-Z_0-9]+$"}
        description: >-
          per-sample variables kept in the gathered dataset (every run's file keeps all of them); default
          H_q, c_total, c_local, toomre_q, impact_rate and the largest clump's size, spin and shape

# A survey builds the whole report from every experiment; a table2 survey only Table 2 and its onset summary
if: {properties: {survey: {const: table2}}}
then:
  properties: {experiments: {required: [standard, restitution, friction, sizes, optical_depth]}}
else:
  properties:
    experiments:
      required: [standard, omega0, gravity_dt, particles, restitution, friction, sizes, optical_depth, density,
                 aggregates, gravity_method, snapshots]

properties:
  survey:
    type: string
    enum: [quick, paper, smoke, custom, table2]
    description: >-
      which survey this is; printed on every table, figure and the report. table2: Table 2's experiments only
      (their table, onset summary and figure; no report)
  label:
    type: string
    minLength: 1
    description: the survey's name on every output (e.g. "quick survey")
  reduced:
    type: string
    description: >-
      what this survey reduces compared with the paper (fewer seeds, distances, orbits, smaller N), printed
      beside every output; empty for the full survey
  seeds:
    type: integer
    minimum: 1
    maximum: 1000
    description: "random seeds per point (the paper: 20); seeds are numbered 1..seeds"
    default: 20
  scene:
    $ref: "#/$defs/dotted_overrides"
    description: the survey's standard scene, as dotted overrides of ringsim's Scene.standard() (the paper's)
  run: {$ref: "#/$defs/run_settings"}
  a_km: {$ref: "#/$defs/distances"}
  bootstrap:
    type: object
    additionalProperties: false
    default: {}
    description: resampling of seeds for the intervals of the accretion distances (Tables 1-2)
    properties:
      samples: {type: integer, minimum: 10, maximum: 100000, default: 2000, description: bootstrap resamples}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.68, description: central interval}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1, description: seed of the resampling}
  steady_state:
    type: object
    additionalProperties: false
    default: {}
    description: the distance of Tables 3-4 and the experiments they read (their grids must include it)
    properties:
      a_km: {type: integer, minimum: 60000, maximum: 1000000, default: 130000, description: "distance of Tables 3-4, km"}
  bench:
    type: object
    additionalProperties: false
    default: {}
    description: the benchmarks shown in the report, what each effect costs (ringsim bench) and accuracy against cost
    properties:
      orbits: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.2, description: orbits per timed run}
      repeats: {type: integer, minimum: 1, maximum: 50, default: 3, description: timed runs per variant (median)}
      accuracy:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          the accuracy-versus-cost study (ringsim bench --study accuracy, rule accuracy_cost): every numerical knob's
          cost per orbit of the standard scene against its errors; the defaults are the study's quick size
        properties:
          size:
            type: string
            enum: [smoke, quick, full]
            default: quick
            description: the study's size (ringsim.studies.effect_costs.SIZES); the keys below replace its numbers
          orbits:
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.05
            description: orbits per timed run of the standard scene (the interval of the c_total deviation)
          repeats:
            type: integer
            minimum: 1
            maximum: 50
            default: 3
            description: interleaved timed runs per knob value, the median is reported
          samples:
            type: integer
            minimum: 1
            maximum: 1000
            default: 10
            description: c_total samples per timed run (between its chunks, outside the timed core calls)
          speeds:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "normal speed at the touch, m/s"}
            default: [0.0002, 0.001, 0.005]
            description: speeds of the head-on two-body impacts of the eps_n error, m/s
          energy_orbits:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 2.0
            description: orbits of the contact-free gravitating cluster whose energy integral drift is measured
          aggregate_orbits:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 1.5
            description: orbits of the prepared aggregate whose spin (Fig. 13's measure) is compared
  snapshot_figures:
    type: object
    additionalProperties: false
    default: {}
    description: which runs the snapshot figures (Figs. 1, 2, 5) show
    properties:
      seed: {type: integer, minimum: 1, maximum: 1000, default: 1, description: seed of the shown runs}
  experiments:
    type: object
    additionalProperties: false
    description: >-
      every experiment of the paper (each feeds tables and figures of the report), and optionally one per
      numerical knob the others do not vary (each feeds the accretion outcome of the accuracy-versus-cost section)
    properties:
      standard: {$ref: "#/$defs/experiment", description: "the standard series (Figs. 3-4)"}
      omega0: {$ref: "#/$defs/experiment", description: "spring frequency omega0/Omega (Table 1, Fig. 7a)"}
      gravity_dt: {$ref: "#/$defs/experiment", description: "gravity update interval dT (Table 1, Fig. 7b)"}
      particles: {$ref: "#/$defs/experiment", description: "particle number N (Table 1, Figs. 7c-d)"}
      restitution: {$ref: "#/$defs/experiment", description: "coefficient of restitution (Tables 2-3, Fig. 8a)"}
      friction: {$ref: "#/$defs/experiment", description: "friction coefficient k_f (Tables 2-3, Fig. 8b)"}
      sizes: {$ref: "#/$defs/experiment", description: "size distribution (Tables 2, 4, Fig. 9)"}
      optical_depth: {$ref: "#/$defs/experiment", description: "optical depth tau (Tables 2-3, Figs. 10-11)"}
      density: {$ref: "#/$defs/experiment", description: "internal density with r and L scaled (Fig. 6)"}
      aggregates: {$ref: "#/$defs/experiment", description: "aggregate spin and shape (Fig. 12)"}
      gravity_method: {$ref: "#/$defs/experiment", description: "gravity expansion x dT (Fig. 13, Appendix A)"}
      snapshots: {$ref: "#/$defs/experiment", description: "large-N snapshots (Figs. 1, 2, 5)"}
      steps_per_impact: {$ref: "#/$defs/experiment", description: "RK4 steps per impact (accuracy versus cost)"}
      stepping: {$ref: "#/$defs/experiment", description: "fast against paper stepping (accuracy versus cost)"}
      integrator: {$ref: "#/$defs/experiment", description: "contact integrator (accuracy versus cost)"}
      gravity_expansion: {$ref: "#/$defs/experiment", description: "linear or constant gravity (accuracy versus cost)"}
      gravity_precision: {$ref: "#/$defs/experiment", description: "gravity in double or mixed precision (accuracy versus cost)"}
