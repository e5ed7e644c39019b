"""A survey of the paper's experiments: the validated plan and the experiments registry (plan), what a run costs
before it runs (cost), distances refined where the accretion outcome changes (refine), and the checks of a SLURM
cluster before submission (slurm)."""
