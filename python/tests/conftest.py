"""Shared fixtures: the `wlmap` command-line tool, to compare the package with it."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _build_cli() -> pathlib.Path:
    """Builds the `wlmap` binary of this repository with cargo and returns its path."""
    out = subprocess.run(
        ["cargo", "build", "--locked", "--bin", "wlmap", "--message-format=json"],
        cwd=REPO,
        check=True,
        stdout=subprocess.PIPE,
    ).stdout.decode()
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable"):
            if msg["target"]["name"] == "wlmap":
                return pathlib.Path(msg["executable"])
    raise RuntimeError("cargo built no wlmap executable")


@pytest.fixture(scope="session")
def cli():
    """Runs `wlmap ARGS…` (the binary named by $WLMAP_BIN, else built here with cargo)."""
    exe = os.environ.get("WLMAP_BIN")
    binary = pathlib.Path(exe) if exe else _build_cli()
    assert binary.exists(), f"no wlmap binary at {binary}"

    def run(*args):
        subprocess.run([str(binary), *map(str, args)], check=True, capture_output=True)

    return run
