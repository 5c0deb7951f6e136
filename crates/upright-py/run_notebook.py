"""Executes a notebook with nbclient; a failing cell fails (exit 1) with its error.
With a second argument, writes the executed notebook there."""

import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

path = Path(sys.argv[1])
nb = nbformat.read(path, as_version=4)
started = time.perf_counter()
try:
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
except CellExecutionError as e:
    print(f"{path}: a cell failed:\n{e}", file=sys.stderr)
    sys.exit(1)
if len(sys.argv) > 2:
    nbformat.write(nb, sys.argv[2])
print(f"{path}: {len(nb.cells)} cells ran in {time.perf_counter() - started:.1f} s")
