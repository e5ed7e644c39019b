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
