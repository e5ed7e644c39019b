#!/usr/bin/env bash
# Builds ringsim from the repository into the new conda environment. Snakemake runs this in the workflow's
# working directory, the repository root (where `snakemake` is started).
set -euo pipefail
python -m pip install --no-deps --no-build-isolation .
