"""The studies `ringsim bench` and `ringsim validate-fast` run, one module each: what each effect costs
(effect_costs), accuracy against cost of every numerical knob (accuracy), the gravity kernels and stepping modes'
speed (speed), and fast stepping's accretion outcomes against paper stepping's (fast_validation)."""
