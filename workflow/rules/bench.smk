# What each effect costs (ringsim bench): gravity, friction/spins, velocity-dependent restitution, sizes,
# measured on and off in one run so the ratios share a machine state.


rule bench:
    output:
        "results/bench/effects.json",
    log:
        "results/logs/bench/effects.log",
    params:
        orbits=config["bench"]["orbits"],
        repeats=config["bench"]["repeats"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        "../envs/ringsim.yaml"
    shell:
        "ringsim bench --orbits {params.orbits} --repeats {params.repeats} --json {output} > {log} 2>&1"


# Accuracy against cost (ringsim bench --study accuracy): every numerical knob (omega0/Omega, steps per impact, dT,
# gravity expansion, stepping scheme, gravity precision, the contact integrator) timed on the standard scene beside
# its errors, and the paper survey's core-hours from the measured costs (the planner's model rescaled by them).


rule accuracy_cost:
    input:
        survey=workflow.source_path("../../config/paper.yaml"),
        schema=workflow.source_path("../../config/schema.yaml"),
    output:
        "results/bench/accuracy_cost.json",
    log:
        "results/logs/bench/accuracy_cost.log",
    params:
        options=accuracy_params,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/ringsim.yaml"
    shell:
        "ringsim bench --study accuracy {params.options} --survey {input.survey} --schema {input.schema} "
        "--json {output} > {log} 2>&1"
