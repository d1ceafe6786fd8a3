"""Shared fixtures: the repository's paths and the CLI binary the package is compared with."""

import os
import pathlib
import subprocess
import tempfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# OpenMDAO writes a `<problem>_out` folder per problem into its working folder: not the
# repository's.
os.environ.setdefault("OPENMDAO_WORKDIR", tempfile.mkdtemp(prefix="downwash-openmdao-"))
os.environ.setdefault("OPENMDAO_REPORTS", "0")


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli_binary():
    """The `downwash` binary of this checkout (`cargo build --release` if it is not built):
    the README's test command builds it first, with `cargo test --release`."""
    binary = pathlib.Path(os.environ.get("DOWNWASH_BIN", ROOT / "target" / "release" / "downwash"))
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "--locked"], cwd=ROOT, check=True)
    return binary


@pytest.fixture
def in_root(monkeypatch):
    """Runs the test from the repository's root, where the README's commands run."""
    monkeypatch.chdir(ROOT)
    return ROOT
