"""`pytest --long` adds the paper-length versions of the hard-case tests (marked `long`); without it they are
deselected, not skipped, so a default run reports only what it ran."""

from __future__ import annotations

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--long", action="store_true", default=False, help="also run the paper-length tests")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "long: a paper-length run, only with --long")
    config.addinivalue_line(
        "markers", "workflow: runs Snakemake on the workflow (dry runs, the smoke survey end to end); run by default"
    )
    config.addinivalue_line(
        "markers", "slurm: starts a one-node SLURM cluster (root and Debian's slurm-wlm, munge); skipped without them"
    )


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--long"):
        return
    kept = [item for item in items if "long" not in item.keywords]
    deselected = [item for item in items if "long" in item.keywords]
    if deselected:
        config.hook.pytest_deselected(items=deselected)
        items[:] = kept
