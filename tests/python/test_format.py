"""The tree is formatted: the C++ by clang-format (.clang-format), the Python by ruff format
(pyproject.toml's [tool.ruff]); scripts/setup.sh installs both. To fix a failure:
`clang-format -i FILE` or `ruff format FILE`."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CPP = ["cpp/*.cpp", "cpp/*.hpp", "apps/*.cpp", "apps/*.hpp", "bench/*.cpp", "tests/cpp/*.cpp", "tests/cpp/*.hpp"]


def tracked(patterns):
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True, check=True)
    return out.stdout.split()


def test_the_cpp_is_clang_formatted():
    exe = shutil.which("clang-format")
    assert exe, "clang-format is not installed (scripts/setup.sh installs Debian's clang-format)"
    files = tracked(CPP)
    assert len(files) > 100
    r = subprocess.run([exe, "--dry-run", "--Werror", *files], cwd=ROOT, capture_output=True, text=True)
    unformatted = sorted({line.split(":")[0] for line in r.stderr.splitlines() if ": error:" in line})
    assert r.returncode == 0, f"not clang-formatted: {unformatted}"


def test_the_python_is_ruff_formatted():
    r = subprocess.run(
        [sys.executable, "-m", "ruff", "format", "--check", "."], cwd=ROOT, capture_output=True, text=True
    )
    assert "No module named ruff" not in r.stderr, "ruff is not installed (requirements-dev.txt has it)"
    assert r.returncode == 0, r.stdout + r.stderr
