"""The C++ unit tests of the core (tests/cpp: box images, restitution, a head-on impact, the Hill energy, the gravity
kernel against a scalar reference), built with the core alone and run by ctest. Needs cmake and Debian's doctest-dev
(.ci/run installs it); skipped without them. By hand: see tests/cpp/CMakeLists.txt."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_core_unit_tests_pass_under_ctest(tmp_path: Path) -> None:
    if shutil.which("cmake") is None or shutil.which("ctest") is None:
        pytest.skip("cmake and ctest are not on PATH")
    build = tmp_path / "build"
    configure = [
        "cmake", "-S", str(ROOT / "tests" / "cpp"), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
        f"-DPython_EXECUTABLE={sys.executable}",
    ]  # fmt: skip
    for cmd in (configure, ["cmake", "--build", str(build), "-j2"], ["ctest", "--test-dir", str(build), "-V"]):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)
        if cmd is configure and proc.returncode != 0 and "doctest" in proc.stderr:
            pytest.skip("doctest is not installed (apt-get install doctest-dev; .ci/run installs it)")
        assert proc.returncode == 0, f"{' '.join(cmd)}:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    assert "Status: SUCCESS!" in proc.stdout and "test cases:  8 |  8 passed" in proc.stdout, proc.stdout[-3000:]
