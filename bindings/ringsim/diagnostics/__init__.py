"""What a run measures and what is made of it: per-sample measures of a state (measures: clumps, dispersions,
aggregates, Renyi entropy), the accretion analysis of runs and surveys (analysis) and the per-run onset summaries
(onsets)."""
