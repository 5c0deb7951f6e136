"""Sweeps and populations on Dask (docs/distributed.md).

The case-index range 0..n is split into contiguous partitions; each partition is one
Dask task that runs the Rust batch on its cases (``upright.population`` /
``upright.sweep`` restricted to ``start..stop``) and returns a pandas DataFrame. Every
case depends only on its index (a population's passenger i comes from its own random
stream; a sweep's case i is one grid point), so the concatenated result is identical,
bit for bit, to the single-process run, whatever the partitions, workers or threads.

>>> from distributed import Client
>>> client = Client("tcp://scheduler:8786")           # or LocalCluster(), SLURMCluster()…
>>> df = upright.distributed.population(n=10_000_000, seed=1, client=client, compute=True)

The workers need ``upright`` installed (the same version). A scenario given as a path
is read on the client and sent as text; a CSV log it names (``profile.csv``) must
exist at the same path on the workers. Ctrl-C on the client stops waiting; tasks
already sent finish on the workers (``client.cancel`` them, or restart the cluster).
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import pandas as pd

import upright
from upright import ProfileLike, Scenario, _upright

__all__ = ["population", "sweep", "bounds"]


def bounds(n: int, partitions: int) -> List[Tuple[int, int]]:
    """``partitions`` contiguous ranges covering 0..n, sizes differing by at most 1."""
    if n < 1:
        raise ValueError(f"n={n}: nothing to split")
    partitions = max(1, min(int(partitions), n))
    edges = [n * k // partitions for k in range(partitions + 1)]
    return [(edges[k], edges[k + 1]) for k in range(partitions)]


def _portable(scenario: Scenario) -> Dict[str, Any]:
    """The scenario as picklable load arguments that need no file on the workers."""
    if isinstance(scenario, _upright.Base):
        raise TypeError(
            "upright.distributed: give the scenario itself (None, a path, TOML text or a "
            "dict), not a loaded one: the workers load it"
        )
    src = upright._source(scenario)
    if "path" in src:
        # Read here; the path stays for messages and for a relative profile.csv.
        with open(src["path"], encoding="utf-8") as f:
            src["text"] = f.read()
        src["path"] = os.path.abspath(src["path"])
    return src


def _load(src: Dict[str, Any], overrides: List[Tuple[str, Any]], profile: Any) -> "_upright.Base":
    return _upright.load(**src, overrides=overrides, profile=profile)


def _task_threads(threads: Optional[int]) -> int:
    # One Rust thread per Dask task by default: Dask runs as many tasks at once as
    # the worker has threads, so the cores are used without oversubscribing them.
    return 1 if threads is None else threads


def _population_part(
    src: Dict[str, Any],
    overrides: List[Tuple[str, Any]],
    profile: Any,
    n: int,
    seed: int,
    groups: Sequence[str],
    start: int,
    stop: int,
    threads: Optional[int],
) -> pd.DataFrame:
    base = _load(src, overrides, profile)
    return upright._population_frame(base, n, seed, groups, start, stop, _task_threads(threads))


def _sweep_part(
    src: Dict[str, Any],
    overrides: List[Tuple[str, Any]],
    profile: Any,
    vary: List[Tuple[str, Any]],
    start: int,
    stop: int,
    threads: Optional[int],
) -> pd.DataFrame:
    base = _load(src, overrides, profile)
    return upright._sweep_frame(base, vary, start, stop, _task_threads(threads))


def _default_partitions(client: Any, n: int) -> int:
    workers_threads = 0
    if client is not None:
        try:
            workers_threads = sum(client.nthreads().values())
        except Exception:  # a client without workers yet
            workers_threads = 0
    if workers_threads == 0:
        workers_threads = os.cpu_count() or 1
    # Four tasks per worker thread balance uneven cases; at least 10,000 cases each
    # keep the per-task cost (loading the scenario, a DataFrame) small.
    return max(1, min(4 * workers_threads, n // 10_000 or 1))


def _run(
    parts: List[Any],
    meta: pd.DataFrame,
    ranges: List[Tuple[int, int]],
    client: Any,
    compute: bool,
) -> Any:
    import dask
    import dask.dataframe as dd

    divisions = tuple(a for a, _ in ranges) + (ranges[-1][1] - 1,)
    # Dask would turn the text columns into Arrow strings (NA for missing); the
    # frames keep the dtypes the single-process run has.
    with dask.config.set({"dataframe.convert-string": False}):
        df = dd.from_delayed(parts, meta=meta, divisions=divisions, verify_meta=False)
        if not compute:
            return df
        if client is not None:
            return client.compute(df, sync=True)
        return df.compute()


def population(
    base: Scenario = None,
    n: int = 10_000,
    seed: int = 1,
    *,
    client: Any = None,
    partitions: Optional[int] = None,
    compute: bool = False,
    groups: Sequence[str] = (),
    threads: Optional[int] = None,
    profile: Optional[ProfileLike] = None,
    **overrides: Any,
) -> Union["dd.DataFrame", pd.DataFrame]:  # noqa: F821
    """``upright.population`` on Dask: passengers 0..n split into ``partitions``
    tasks (default: four per worker thread, at least 10,000 passengers each). Returns
    a Dask DataFrame indexed by case (``compute=True``: the pandas DataFrame, equal
    to ``upright.population(base, n, seed, …)`` bit for bit). ``client``: a
    ``distributed.Client`` (default: Dask's current scheduler). ``threads``: Rust
    threads per task (default 1: Dask runs one task per worker thread)."""
    from dask import delayed

    src = _portable(base)
    ov = upright._overrides(overrides)
    prof = upright._profile(profile)
    prof = None if prof is None else (prof[0].tolist(), prof[1].tolist())
    n = int(n)
    # Loading here checks the scenario and the groups before anything is sent, and
    # gives the columns and dtypes (an empty frame) without running a case.
    meta = _population_part(src, ov, prof, n, int(seed), groups, 0, 0, 1)
    ranges = bounds(n, partitions or _default_partitions(client, n))
    parts = [
        delayed(_population_part, pure=True)(src, ov, prof, n, int(seed), tuple(groups), a, b, threads)
        for a, b in ranges
    ]
    return _run(parts, meta, ranges, client, compute)


def sweep(
    base: Scenario = None,
    vary: Optional[Mapping[str, Any]] = None,
    *,
    client: Any = None,
    partitions: Optional[int] = None,
    compute: bool = False,
    threads: Optional[int] = None,
    profile: Optional[ProfileLike] = None,
    **overrides: Any,
) -> Union["dd.DataFrame", pd.DataFrame]:  # noqa: F821
    """``upright.sweep`` on Dask: the grid's cases split into ``partitions`` tasks.
    Returns a Dask DataFrame indexed by case (``compute=True``: the pandas DataFrame,
    equal to ``upright.sweep(base, vary, …)`` bit for bit)."""
    from dask import delayed

    if not vary:
        raise upright.ScenarioError(
            'nothing to sweep\n  fix: give vary={key: values, …}, e.g. vary={"profile.peak_mps2": "-1:-3:21"}'
        )
    src = _portable(base)
    ov = upright._overrides(overrides)
    prof = upright._profile(profile)
    prof = None if prof is None else (prof[0].tolist(), prof[1].tolist())
    axes = upright._vary(vary)
    meta = _sweep_part(src, ov, prof, axes, 0, 0, 1)
    n = 1
    for _, values in _upright.sweep(_load(src, ov, prof), axes, start=0, stop=0)["axes"]:
        n *= len(values)
    ranges = bounds(n, partitions or _default_partitions(client, n))
    parts = [
        delayed(_sweep_part, pure=True)(src, ov, prof, axes, a, b, threads) for a, b in ranges
    ]
    return _run(parts, meta, ranges, client, compute)
