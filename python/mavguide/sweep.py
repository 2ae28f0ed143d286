"""``mavguide.sweep``: batches over a grid of maps and scenario settings, each split into
chunks that run as separate tasks, here or on a Dask cluster (docs/python.md "Sweeps").

Every task is one chunk of one batch, ``batch(..., shard=(k, n))``, a plain function of plain
data: it runs wherever ``mavguide`` is installed and the maps can be read (on a cluster: a
shared file system). The chunks' rows are put back in plan order, so the result is the same
DataFrame whatever the chunking, the cluster or the order the tasks finish in.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import pandas as pd

from . import _mavguide
from .errors import InputError

PathLike = Union[str, "os.PathLike[str]"]

#: The most tasks one sweep may make (maps x grid points x chunks).
MAX_TASKS = 100_000


def _nested(key: str, value: Any) -> Dict[str, Any]:
    """``"faults.wind_mps", v`` as ``{"faults": {"wind_mps": v}}``."""
    parts = key.split(".")
    if any(p == "" for p in parts):
        raise InputError(f"grid: `{key}` is not a scenario field's name (as `faults.wind_mps`)")
    out: Dict[str, Any] = {parts[-1]: value}
    for p in reversed(parts[:-1]):
        out = {p: out}
    return out


def _map_path(m: Any) -> str:
    """A map as workers find it: an absolute path (a ``World`` read from a file gives its file)."""
    from . import World

    if isinstance(m, World):
        if not os.path.isfile(m.source):
            raise InputError(
                f"maps: `{m.source}` was not read from a file; a sweep's tasks read their maps "
                "from files (write it with json.dump and give the path)"
            )
        m = m.source
    if not isinstance(m, (str, os.PathLike)):
        raise InputError(f"maps: expected a path, got {type(m).__name__}")
    return os.path.abspath(os.fspath(m))


def _task(spec: Dict[str, Any]) -> pd.DataFrame:
    """One chunk of one batch: the work a sweep hands a worker."""
    from . import batch

    return batch(spec["scenario"], **spec["kwargs"])


def sweep(
    scenario: Union[None, PathLike, Mapping[str, Any]] = None,
    *,
    maps: Union[PathLike, Sequence[Any]],
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    protocol: str = "perimeter",
    spacing: float = 25.0,
    area: Optional[Tuple[float, float, float, float]] = None,
    runs: int = 64,
    seed: int = 1,
    min_distance: float = 100.0,
    chunks: int = 1,
    threads: Optional[int] = None,
    client: Any = None,
) -> pd.DataFrame:
    """Flies a batch for every map and every point of ``grid``, and returns their runs as one
    DataFrame: ``map``, one column per grid field (its value at the point), then the runs
    CSV's columns (``mavguide batch --out``), maps in the order given, grid points in
    ``itertools.product`` order (the first field slowest), runs in plan order.

    ``grid`` maps scenario fields, by their dotted names (``"guidance.mode"``,
    ``"faults.wind_mps"``, ``"sensor.range_m"``, ``"vehicle.model"``), to the values to try.
    ``scenario`` (a file or a dict) gives the other settings; the protocol arguments are
    ``batch``'s. Each batch is split into ``chunks`` tasks (``batch(shard=(k, chunks))``).

    ``client``: a ``dask.distributed.Client`` (a ``LocalCluster``, or a cluster of
    dask-jobqueue or dask-kubernetes) runs the tasks on its workers; None runs them here, one
    after another. The result is the same either way, bit for bit.
    """
    from . import _merge, _plain

    map_list = [maps] if isinstance(maps, (str, os.PathLike)) else list(maps)
    if not map_list:
        raise InputError("maps: no map given")
    paths = [_map_path(m) for m in map_list]
    grid = dict(grid or {})
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
            raise InputError(f"grid: `{key}`: expected a list of values, got {values!r}")
        if len(values) == 0:
            raise InputError(f"grid: `{key}` has no value")
        if key == "map":
            raise InputError("grid: give the maps as `maps`, not in the grid")
    if not (isinstance(chunks, int) and chunks >= 1):
        raise InputError(f"chunks must be a whole number >= 1, got {chunks!r}")
    keys = list(grid)
    points = list(itertools.product(*(list(grid[k]) for k in keys)))
    total = len(paths) * len(points) * chunks
    if total > MAX_TASKS:
        raise InputError(f"the sweep makes {total} tasks; at most {MAX_TASKS}")
    if isinstance(scenario, (str, os.PathLike)):
        # Read here, so that workers need only the maps.
        base: Any = _mavguide.read_scenario(os.fspath(scenario))
    else:
        base = _plain(scenario) if scenario is not None else None
    specs: List[Dict[str, Any]] = []
    labels: List[Tuple[str, Tuple[Any, ...]]] = []
    for path in paths:
        for point in points:
            table: Dict[str, Any] = {}
            if base is not None:
                _merge(table, base)
            for key, value in zip(keys, point):
                _merge(table, _nested(key, _plain(value)))
            table["map"] = path
            for k in range(1, chunks + 1):
                specs.append(
                    {
                        "scenario": table,
                        "kwargs": dict(
                            protocol=protocol,
                            spacing=float(spacing),
                            area=area,
                            runs=int(runs),
                            seed=int(seed),
                            min_distance=float(min_distance),
                            threads=threads,
                            shard=(k, chunks),
                        ),
                    }
                )
                labels.append((path, point))
    if client is None:
        frames = [_task(s) for s in specs]
    else:
        futures = client.map(_task, specs, pure=False)
        frames = client.gather(futures)
    return _gathered(frames, labels, keys, chunks)


def _gathered(
    frames: Sequence[pd.DataFrame],
    labels: Sequence[Tuple[str, Tuple[Any, ...]]],
    keys: Sequence[str],
    chunks: int,
) -> pd.DataFrame:
    """The chunks' rows as one frame, each batch's runs back in plan order."""
    batches: List[pd.DataFrame] = []
    for start in range(0, len(frames), chunks):
        parts = [f for f in frames[start : start + chunks] if len(f)]
        path, point = labels[start]
        rows = (
            pd.concat(parts, ignore_index=True)
            if parts
            else frames[start].iloc[0:0].copy()
        )
        rows = rows.sort_values("index", kind="stable").reset_index(drop=True)
        # The scenario is recorded on a batch's first row, as the unsharded file has it.
        if "scenario" in rows and len(rows):
            text = next((s for s in rows["scenario"] if s != ""), "")
            rows["scenario"] = [text] + [""] * (len(rows) - 1)
        lead = {"map": [path] * len(rows)}
        for key, value in zip(keys, point):
            lead[key] = [value] * len(rows)
        batches.append(pd.concat([pd.DataFrame(lead), rows], axis=1))
    out = pd.concat(batches, ignore_index=True)
    out.attrs = {}
    return out
