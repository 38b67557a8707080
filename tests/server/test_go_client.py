"""The Go client (clients/go), built with the Go toolchain and run against a live server."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from dav.server.protocol import Code

GO = Path(__file__).resolve().parents[2] / "clients" / "go"
# CI has Go (.ci/run makes sure); elsewhere, without it, these skip
pytestmark = pytest.mark.skipif(
    shutil.which("go") is None and not os.environ.get("CI"), reason="no Go toolchain"
)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    out = tmp_path_factory.mktemp("go") / "dav-example"
    env = os.environ | {"GOFLAGS": "-mod=mod", "GOTOOLCHAIN": "local"}
    subprocess.run(["go", "vet", "./..."], cwd=GO, check=True, env=env)
    subprocess.run(["go", "build", "-o", str(out), "./cmd/dav-example"], cwd=GO, check=True,
                   env=env)  # fmt: skip
    return out


def run(example, system, *args):
    host, port = system.address
    done = subprocess.run([str(example), "-server", f"{host}:{port}", *args],
                          capture_output=True, text=True, timeout=30)  # fmt: skip
    return done, [json.loads(line) for line in done.stdout.splitlines()]


def test_the_go_client_lists_reads_and_commands(serve, example):
    system = serve()
    done, lines = run(example, system, "-v", "0.25", "-omega", "-0.1")
    assert done.returncode == 0, done.stderr
    assert lines[0] == {"devices": ["laser", "base", "clock", "truth"]}
    assert lines[1]["laser_beams"] == 361 and lines[1]["nearest"] > 0
    assert system.server.devices["base"].command.read().value.tolist() == [0.25, -0.1]
    assert lines[1]["velocity"][0] == pytest.approx(0.25, abs=0.05)
    assert lines[2]["bad_command"].startswith(f"server error {Code.BAD_COMMAND}: ")


def test_the_go_client_signs_its_datagrams_with_the_secret(serve, example):
    system = serve(secret=b"open sesame")
    done, lines = run(example, system, "-secret", "open sesame")
    assert done.returncode == 0 and lines[0]["devices"][0] == "laser"
    refused, _ = run(example, system, "-secret", "wrong")
    assert refused.returncode == 1 and "no answer from the server" in refused.stderr
    assert system.server.stats["unauthenticated"] > 0
