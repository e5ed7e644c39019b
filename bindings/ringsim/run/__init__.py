"""One run: a scene advanced to one netCDF file with its diagnostics and checkpoints (runner), the files' checks and
recovery (files), and a run's snapshots as a movie (animate)."""
