"""What the workflow's scripts share: reading their arguments from Snakemake's `snakemake` object, or from the
command line when run on their own, and sending their messages to the rule's log."""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def logged(log: str | None) -> Iterator[logging.Logger]:
    """Messages (and any traceback) to the rule's log file, or to stderr outside Snakemake."""
    logger = logging.getLogger("ringsim.workflow")
    logger.setLevel(logging.INFO)
    handler: logging.Handler
    if log:
        Path(log).parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(log, mode="w", encoding="utf-8")
    else:
        handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(message)s"))
    logger.addHandler(handler)
    try:
        yield logger
    except Exception:
        logger.exception("failed")
        raise
    finally:
        logger.removeHandler(handler)
        handler.close()


REPO = Path(__file__).resolve().parents[2]


def plan_from_config(config_path: str) -> Any:
    """The survey plan of a configuration file, validated as the Snakefile does (for a script run on its own)."""
    from ringsim.survey import plan as survey

    return survey.load(config_path, REPO / "config" / "schema.yaml")


def write_dataset(dataset: Any, output: str) -> None:
    """ringsim.run.runner.write_atomic into a folder made if needed: the output appears only complete."""
    from ringsim.run.runner import write_atomic

    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(dataset, out)
