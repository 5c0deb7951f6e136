"""Shared fixtures: the repository, and the `upright` command the rows are compared
with (UPRIGHT_CLI, else target/release/upright; ci.sh builds it)."""

import csv
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> str:
    path = os.environ.get("UPRIGHT_CLI") or str(REPO / "target" / "release" / "upright")
    if not os.access(path, os.X_OK):
        pytest.fail(
            f"the upright command is not at {path}: build it (cargo build --release) or set UPRIGHT_CLI"
        )
    return path


def run_cli(cli: str, *args: str) -> subprocess.CompletedProcess:
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"upright {' '.join(map(str, args))}: {p.stderr}"
    return p


def read_csv(path) -> tuple:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def _bits(x: float) -> int:
    return int(np.float64(x).view(np.int64))


def assert_same_rows(path, df) -> None:
    """The CLI's CSV and the frame hold the same rows, bit for bit: numbers are
    parsed from the CLI's shortest round-trip text and compared by their bits (the
    CLI writes NaN and ±inf as an empty cell); text cells as text (an empty cell
    is None or NaN in the frame)."""
    header, body = read_csv(path)
    assert list(df.columns) == header
    assert len(body) == len(df)
    for j, col in enumerate(header):
        cells = [r[j] for r in body]
        s = df[col]
        if s.dtype.kind in "fiu":
            for i, (cell, v) in enumerate(zip(cells, s.to_numpy())):
                v = float(v)
                if cell == "":
                    assert not math.isfinite(v), (col, i, cell, v)
                else:
                    assert _bits(float(cell)) == _bits(v), (col, i, cell, repr(v))
        else:
            got = [
                "" if v is None or (isinstance(v, float) and math.isnan(v)) else str(v)
                for v in s.astype(object)
            ]
            assert got == cells, col
