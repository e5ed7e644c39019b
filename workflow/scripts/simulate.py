"""One survey run: a scene and its run settings (JSON) to one netCDF file, resuming from a checkpoint left by an
interrupted job.

Outside Snakemake:  python workflow/scripts/simulate.py --params run.json -o results/runs/x.nc [--log x.log]
where run.json holds {"scene": {...nested scene...}, "settings": {...RunSettings fields...}}.
"""

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import TextIO, cast

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged  # noqa: E402

from ringsim.run.runner import Progress, RunSettings, checkpoint_path, run  # noqa: E402
from ringsim.scene import Scene  # noqa: E402


def simulate(params: str, output: str, log: str | None) -> None:
    spec = json.loads(params)
    scene = Scene.from_dict(spec["scene"])
    settings_dict = dict(spec["settings"])
    for key in ("renyi_grids", "renyi_q"):
        settings_dict[key] = tuple(settings_dict[key])
    settings = RunSettings(**settings_dict)
    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    with logged(log) as logger:
        resume = checkpoint_path(out).exists()
        logger.info("run %s: %s", out, "resuming from its checkpoint" if resume else "from the start")
        logger.info("scene %s", json.dumps(scene.as_dict()))
        try:
            run(scene, out, settings, force=True, resume=resume, progress=Progress(settings.orbits, _stream(logger)))
        except ValueError as err:
            if not resume or "checkpoint" not in str(err):
                raise
            logger.info("checkpoint not usable (%s): starting again", err)
            run(scene, out, settings, force=True, resume=False, progress=Progress(settings.orbits, _stream(logger)))
        logger.info("done")


class _Stream:
    """Progress lines into the log."""

    def __init__(self, logger: logging.Logger) -> None:
        self.logger = logger

    def write(self, text: str) -> int:
        if text.strip():
            self.logger.info(text.strip())
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


def _stream(logger: logging.Logger) -> TextIO:
    """The log as the text stream ringsim's progress writes to (it uses write, flush and isatty alone)."""
    return cast(TextIO, _Stream(logger))


def main() -> None:
    sm = _sm
    if sm is not None:
        simulate(sm.params.run, sm.output[0], sm.log[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--params", required=True, help="JSON file with the run's scene and settings")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--log")
    args = parser.parse_args()
    simulate(Path(args.params).read_text(encoding="utf-8"), args.output, args.log)


if __name__ == "__main__":
    main()
