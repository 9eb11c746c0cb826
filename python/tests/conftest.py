"""Shared fixtures of the Python tests: the CLI binary and small synthetic sequences written by it."""
import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("TMTRACK_CLI")
    if not path or not pathlib.Path(path).exists():
        pytest.fail("TMTRACK_CLI must name the built tmtrack binary (CTest sets it)")
    return path


@pytest.fixture(scope="session")
def otb_folder(cli, tmp_path_factory):
    """A 20-frame 160x120 satellite scene in OTB layout (JPEG frames, groundtruth_rect.txt)."""
    out = tmp_path_factory.mktemp("seq") / "sat"
    subprocess.run([cli, "synth", "satellite", str(out), "--frames", "20", "--size", "160x120"], check=True,
                   capture_output=True)
    return out


@pytest.fixture(scope="session")
def ground_folder(cli, tmp_path_factory):
    """A 20-frame 160x120 ground scene (BGR) in OTB layout."""
    out = tmp_path_factory.mktemp("seq") / "ground"
    subprocess.run([cli, "synth", "ground", str(out), "--frames", "20", "--size", "160x120"], check=True,
                   capture_output=True)
    return out
