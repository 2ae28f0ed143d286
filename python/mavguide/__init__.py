"""mavguide from Python: maps, flights, batches, pictures and reports (docs/python.md).

The numbers are the command line's, bit for bit: every call here is the library call
``mavguide`` makes for the same command, and the records (the run JSON, the trajectory CSV,
the runs CSV) are read from what the CLI's writers produce.

    >>> import mavguide
    >>> run = mavguide.fly("examples/single-building.toml")
    >>> run.outcome, run.time_s
    ('reached', ...)
    >>> mavguide.plot(run, "fig.png")
"""

from __future__ import annotations

import copy
import json
import os
import tempfile
from collections.abc import Mapping
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union, cast

import numpy as np
import pandas as pd

from . import _mavguide
from .errors import (
    InputError,
    InternalError,
    MapError,
    MavguideError,
    OutputError,
    ScenarioError,
)

__all__ = [
    "World",
    "Run",
    "fly",
    "Observation",
    "Agent",
    "batch",
    "compare",
    "sweep",
    "plot",
    "report",
    "MavguideError",
    "InputError",
    "MapError",
    "ScenarioError",
    "OutputError",
    "InternalError",
]

__version__ = "0.1.0"

PathLike = Union[str, "os.PathLike[str]"]
#: A scenario table, or a map's GeoJSON: names to values.
Table = Mapping[str, Any]
Window = Tuple[float, float, float, float]

# ---------------------------------------------------------------------------------------------
# Maps


class World:
    """A validated map. ``World.load(path)``, ``World.from_geojson(dict)`` or
    ``World.from_polygons([[(east, north), ...], ...])``; pass it as ``map=`` to ``fly`` and
    ``batch`` to fly many scenarios over one map without reading it again."""

    __slots__ = ("_inner",)

    def __init__(self, inner: _mavguide.World) -> None:
        self._inner = inner

    @classmethod
    def load(
        cls,
        path: PathLike,
        *,
        origin: Optional[Tuple[float, float]] = None,
        max_segment: Optional[float] = None,
        bbox: Optional[Window] = None,
        merge_gap: Optional[float] = None,
        allow_truncated: bool = False,
    ) -> "World":
        """Reads a map file: GeoJSON (local metres or WGS84), ``.osm`` or ``.osm.pbf``. The
        options are the CLI's map flags (``--origin LAT,LON``, ``--max-segment``, ``--bbox``,
        ``--merge-gap``, ``--allow-truncated``)."""
        return cls(
            _mavguide.World.load(
                os.fspath(path),
                origin=origin,
                max_segment=max_segment,
                bbox=bbox,
                merge_gap=merge_gap,
                allow_truncated=allow_truncated,
            )
        )

    @classmethod
    def from_geojson(
        cls,
        geojson: Union[Table, str],
        *,
        label: str = "<geojson>",
        origin: Optional[Tuple[float, float]] = None,
        max_segment: Optional[float] = None,
    ) -> "World":
        """A map from a GeoJSON object (a dict, or its text), read as a map file is.
        ``label`` names it in errors and in the scenarios flown over it."""
        text = geojson if isinstance(geojson, str) else json.dumps(_plain(geojson))
        return cls(
            _mavguide.World.from_geojson_text(
                text, label, origin=origin, max_segment=max_segment
            )
        )

    @classmethod
    def from_polygons(
        cls,
        buildings: Iterable[Any],
        walls: Iterable[Sequence[Tuple[float, float]]] = (),
        *,
        label: str = "<polygons>",
        max_segment: Optional[float] = None,
    ) -> "World":
        """A map in local metres (east, north) from buildings and free-standing walls.

        Each building is a ring ``[(e, n), ...]``, a list of rings (the outer one first, then
        courtyards), or a shapely-like object (anything with ``__geo_interface__``: a Polygon,
        a MultiPolygon, a LineString is a wall). Rings may be closed or not. Errors name the
        feature by its position: buildings first, then walls."""
        rings: List[List[List[Tuple[float, float]]]] = []
        lines: List[List[Tuple[float, float]]] = [_points(w) for w in walls]
        for b in buildings:
            geo = getattr(b, "__geo_interface__", None)
            if geo is not None:
                kind, coords = geo["type"], geo["coordinates"]
                if kind == "Polygon":
                    rings.append([_points(r) for r in coords])
                elif kind == "MultiPolygon":
                    rings.extend([_points(r) for r in p] for p in coords)
                elif kind == "LineString":
                    lines.append(_points(coords))
                elif kind == "MultiLineString":
                    lines.extend(_points(c) for c in coords)
                else:
                    raise MapError(f"{label}: a {kind} is neither a building nor a wall")
            elif _is_ring(b):
                rings.append([_points(b)])
            else:
                rings.append([_points(r) for r in b])
        return cls(
            _mavguide.World.from_rings(rings, lines, label, max_segment=max_segment)
        )

    @property
    def source(self) -> str:
        """The file it was read from, or its label (``<geojson>``, ``<polygons>``)."""
        return os.fspath(self._inner.source)

    @property
    def warnings(self) -> List[str]:
        """What reading it warned of (skipped geometries, overlapping buildings)."""
        return list(self._inner.warnings)

    @property
    def bounds(self) -> Tuple[float, float, float, float]:
        """``(west, south, east, north)`` of its walls, metres."""
        return self._inner.bounds

    @property
    def area(self) -> Optional[Window]:
        """The area the map was made for (``mavguide gen city`` records it), if any."""
        return self._inner.area

    @property
    def obstacle_count(self) -> int:
        """Wall segments: the guidance's obstacles."""
        return self._inner.obstacle_count

    @property
    def building_count(self) -> int:
        """Buildings (free-standing walls not counted)."""
        return self._inner.building_count

    def __repr__(self) -> str:
        return repr(self._inner)


def _is_ring(x: Any) -> bool:
    """``[(e, n), ...]`` rather than ``[[(e, n), ...], ...]``."""
    try:
        first = x[0][0]
    except (TypeError, IndexError, KeyError):
        return True
    return isinstance(first, (int, float, np.integer, np.floating))


def _points(ring: Iterable[Any]) -> List[Tuple[float, float]]:
    out = []
    for p in ring:
        if len(p) < 2:
            raise MapError(f"a point needs east and north, got {p!r}")
        out.append((float(p[0]), float(p[1])))
    return out


# ---------------------------------------------------------------------------------------------
# Scenarios


def _plain(x: Any) -> Any:
    """``x`` with numpy values, tuples and paths made plain Python values (what a TOML table
    holds), so that a dict from a notebook reads as the same file would."""
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    return x


# A scenario table's fields that a bare string names: `guidance="enhanced"` is
# `guidance={"mode": "enhanced"}`.
_SHORTHAND = {"guidance": "mode", "vehicle": "model", "sensor": "kind"}


def _merge(base: Dict[str, Any], over: Table) -> None:
    """Sets every field of ``over`` in ``base``, table by table. A target given replaces the
    file's whole target (a position and a track cannot both be set), as ``--target`` does."""
    for key, value in over.items():
        if key in _SHORTHAND and isinstance(value, str):
            value = {_SHORTHAND[key]: value}
        if key == "target" or not (
            isinstance(value, Mapping) and isinstance(base.get(key), Mapping)
        ):
            base[key] = copy.deepcopy(value)
        else:
            _merge(base[key], value)


def _scenario(
    scenario: Union[None, PathLike, Table], overrides: Table
) -> Tuple[Dict[str, Any], str, Optional[World]]:
    """The scenario table, where it came from (for errors) and the World given as ``map``."""
    if scenario is None:
        table: Dict[str, Any] = {}
        origin = "arguments"
    elif isinstance(scenario, (str, os.PathLike)):
        origin = os.fspath(scenario)
        table = _mavguide.read_scenario(origin)
    elif isinstance(scenario, Mapping):
        table = {}
        _merge(table, _plain(scenario))
        origin = "scenario"
    else:
        raise InputError(
            f"scenario: expected a path, a dict or None, got {type(scenario).__name__}"
        )
    overrides = dict(overrides)
    world = None
    m = overrides.pop("map", None)
    if m is None and isinstance(table.get("map"), World):
        m = table["map"]
    if isinstance(m, World):
        world = m
        table["map"] = m.source
    elif m is not None:
        table["map"] = os.fspath(m)
    _merge(table, _plain(overrides))
    return table, origin, world


# ---------------------------------------------------------------------------------------------
# Flights

_TRAJECTORY_TEXT = ("state", "event", "scenario")
_INTEGER_COLUMNS = ("index", "transitions", "missed_corners")
_NULLABLE_INTEGER_COLUMNS = ("obstacle", "collision_obstacle")
_RUNS_TEXT = (
    "outcome",
    "class",
    "infeasible_reason",
    "scenario",
    "sweep_param",
    "sweep_value",
    "map",
    "guidance",
)


def _read_csv_text(path: str) -> pd.DataFrame:
    # Every cell as written; numbers are converted below with a correctly rounded parse, so
    # they are the values the CSV's decimal text names.
    return pd.read_csv(path, dtype=str, keep_default_na=False, na_filter=False)


def _floats(cells: "pd.Series[str]") -> np.ndarray:
    """The column's decimal text as float64 (an empty cell is NaN); a column of text the
    package does not know yet (a newer writer's) stays text."""
    try:
        return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
    except ValueError:
        return cells.to_numpy(dtype=str)


class Run:
    """One flight: how it ended (``outcome``, ``time_s``, ...), its state changes
    (``transitions``), every step (``trajectory``) and the run JSON (``report``)."""

    def __init__(self, flight: _mavguide.Flight) -> None:
        self._flight = flight
        self._trajectory: Optional[Dict[str, np.ndarray]] = None
        #: ``mavguide run --json``'s object.
        self.report: Dict[str, Any] = flight.report()

    @property
    def outcome(self) -> str:
        """``reached``, ``collided`` or ``timeout``."""
        return str(self.report["outcome"])

    @property
    def time_s(self) -> float:
        """Flight time, s."""
        return float(self.report["time_s"])

    @property
    def path_length_m(self) -> float:
        """The path flown, m."""
        return float(self.report["path_length_m"])

    @property
    def min_clearance_m(self) -> float:
        """The closest approach to a wall, m."""
        return float(self.report["min_clearance_m"])

    @property
    def min_target_distance_m(self) -> float:
        """The closest approach to the target, m."""
        return float(self.report["min_target_distance_m"])

    @property
    def collision(self) -> Optional[Dict[str, Any]]:
        """Where and when it hit a wall, or None."""
        return cast(Optional[Dict[str, Any]], self.report.get("collision"))

    @property
    def transitions(self) -> List[Dict[str, Any]]:
        """Every state change (``t_s``, ``position``, ``from``, ``to``), the start-up one first."""
        return cast(List[Dict[str, Any]], self.report["transitions"])

    @property
    def state_sequence(self) -> List[str]:
        """The states entered, in order."""
        return cast(List[str], self.report["state_sequence"])

    @property
    def scenario(self) -> Dict[str, Any]:
        """The scenario flown, every field filled in (the run JSON's ``scenario``)."""
        return cast(Dict[str, Any], self.report["scenario"])

    @property
    def world(self) -> World:
        """The map flown over."""
        return World(self._flight.world())

    @property
    def trajectory(self) -> Dict[str, np.ndarray]:
        """Every step: the trajectory CSV's columns (``mavguide run --trajectory``), by name,
        as numpy arrays holding the numbers as the CSV writes them. ``state``, ``event`` and
        ``scenario`` are strings (empty where the CSV's cell is); ``obstacle`` and
        ``heading_cmd_deg`` are NaN where the CSV's cell is empty."""
        if self._trajectory is None:
            # Read in Rust from the CSV's text: the number columns' buffers are handed to
            # numpy as they are, without a copy.
            columns = self._flight.trajectory_columns(list(_TRAJECTORY_TEXT))
            self._trajectory = {
                name: col if isinstance(col, np.ndarray) else np.array(col, dtype=str)
                for name, col in columns.items()
            }
        return self._trajectory

    def plot(self, path: PathLike, **options: Any) -> None:
        """``mavguide.plot(self, path, ...)``."""
        plot(self, path, **options)

    def save_report(self, path: PathLike) -> None:
        """``mavguide.report(self, path)``."""
        report(self, path)

    def __repr__(self) -> str:
        return (
            f"Run(outcome={self.outcome!r}, time_s={self.time_s}, "
            f"path_length_m={self.path_length_m})"
        )


def fly(scenario: Union[None, PathLike, Table] = None, **fields: Any) -> Run:
    """Flies one scenario, as ``mavguide run`` does.

    ``scenario`` is a scenario file (TOML), a dict of the file's fields, or None; keyword
    arguments set fields by the file's names, table by table, over it: ``map`` (a path or a
    ``World``), ``start={"position": [e, n], "heading_deg": h}``,
    ``target={"position": [e, n]}`` (or ``{"track": [[t, e, n], ...]}``), ``sensor``,
    ``guidance={"mode": "enhanced", ...}`` (or ``guidance="enhanced"``), ``vehicle``, ``sim``.

    ``guidance`` may also be your own guidance (docs/python.md "Your own guidance"): a
    callable ``f(obs) -> yaw_rate`` or an object with ``step(obs) -> yaw_rate`` (rad/s,
    positive to the right), flown in the same simulator and judged the same way.
    """
    agent = fields.pop("guidance") if _is_agent(fields.get("guidance")) else None
    table, origin, world = _scenario(scenario, fields)
    inner = world._inner if world is not None else None
    return Run(_mavguide.fly(table, origin, inner, agent))


#: Your own guidance: a callable ``f(obs) -> yaw_rate`` or an object with ``step(obs)`` (and,
#: optionally, ``reset()``, called before each flight); ``obs`` is an ``Observation``.
Agent = Any

#: The observation an agent's step reads (docs/python.md "Your own guidance").
Observation = _mavguide.Observation


def _is_agent(g: Any) -> bool:
    """A Python guidance, rather than a mode's name or a ``guidance`` table."""
    return (
        g is not None
        and not isinstance(g, (str, Mapping))
        and (callable(g) or hasattr(g, "step"))
    )


def _agent_name(g: Any) -> str:
    """How a comparison's ``guidance`` column names a Python guidance: its ``name``
    attribute, else its ``__name__`` (a function, a class), else its class's name."""
    name = getattr(g, "name", None)
    if isinstance(name, str):
        return name
    name = getattr(g, "__name__", None)
    return name if isinstance(name, str) else type(g).__name__


def _write(path: PathLike, data: Union[bytes, str]) -> None:
    raw = data if isinstance(data, bytes) else data.encode("utf-8")
    try:
        with open(path, "wb") as f:
            f.write(raw)
    except OSError as e:
        raise OutputError(f"{os.fspath(path)}: {e.strerror or e}") from e


def plot(
    run: Run,
    path: PathLike,
    *,
    size: Optional[Tuple[int, int]] = None,
    zoom: Optional[Window] = None,
    endpoints: bool = False,
    title: Optional[str] = None,
) -> None:
    """Draws the flight over its map to ``path`` (``.svg`` or ``.png``): the file
    ``mavguide run --plot path`` writes, with its options (``--size``, ``--zoom``,
    ``--endpoints``, ``--title``)."""
    data = run._flight.picture(
        os.fspath(path), size=size, zoom=zoom, endpoints=endpoints, title=title
    )
    _write(path, data)


def report(run: Run, path: PathLike) -> None:
    """Writes the interactive HTML report ``mavguide run --report path`` writes."""
    _write(path, run._flight.html_report())


# ---------------------------------------------------------------------------------------------
# Batches


class _Progress:
    """A tqdm bar (``tqdm.auto``: a widget in notebooks) the batch ticks from its workers."""

    def __init__(self) -> None:
        self.bar: Any = None

    def start(self, total: int) -> None:
        from tqdm.auto import tqdm  # type: ignore[import-untyped,unused-ignore]

        self.close()  # a comparison starts one bar per map
        self.bar = tqdm(total=total, unit="run")

    def tick(self) -> None:
        if self.bar is not None:
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _runs_frame(cells: pd.DataFrame) -> pd.DataFrame:
    """The runs CSV's cells as typed columns: text, integers, nullable integers, floats."""
    columns: Dict[str, Any] = {}
    for name in cells.columns:
        col = cells[name]
        if name in _RUNS_TEXT:
            columns[name] = col.to_numpy(dtype=str)
        elif name in _INTEGER_COLUMNS:
            columns[name] = col.astype(np.int64).to_numpy()
        elif name in _NULLABLE_INTEGER_COLUMNS:
            columns[name] = pd.array(
                [int(c) if c != "" else None for c in col], dtype="Int64"
            )
        else:
            columns[name] = _floats(col)
    return pd.DataFrame(columns, columns=list(cells.columns))


def batch(
    scenario: Union[None, PathLike, Table] = None,
    *,
    map: Union[None, PathLike, World] = None,
    protocol: str = "perimeter",
    spacing: float = 25.0,
    area: Optional[Window] = None,
    runs: int = 64,
    seed: int = 1,
    min_distance: float = 100.0,
    guidance: Union[None, str, Table, Agent] = None,
    vehicle: Union[None, str, Table] = None,
    sensor: Union[None, str, Table] = None,
    range: Optional[float] = None,
    sensor_model: Optional[str] = None,
    max_time: Optional[float] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    shard: Optional[Tuple[int, int]] = None,
) -> pd.DataFrame:
    """Flies a batch, as ``mavguide batch`` does, and returns its runs CSV (``--out``) as a
    DataFrame, one row per run; the summary (``--json``'s object) is in ``.attrs["summary"]``.

    The keyword arguments are the CLI's flags, snake_cased: ``protocol`` (``perimeter``: starts
    every ``spacing`` metres along the edge of ``area`` (west, south, east, north), or
    ``random``: ``runs`` pairs from ``seed`` at least ``min_distance`` apart), ``guidance``,
    ``vehicle``, ``sensor``, ``range``, ``sensor_model``, ``max_time``, ``threads``.
    ``scenario`` (a file or a dict) gives the other settings; the protocol sets starts and
    targets. The runs fly without the GIL; ``progress=True`` shows a progress bar.
    ``shard=(k, n)`` flies slice ``k`` of ``n`` only, as ``--shard K/N`` does.

    ``guidance`` may be your own guidance (see ``fly``): its runs fly one after another, with
    the GIL, and the file records no scenario for them."""
    agent = guidance if _is_agent(guidance) else None
    overrides = _flag_fields(
        guidance=None if agent is not None else guidance,
        vehicle=vehicle,
        sensor=sensor,
        range=range,
        sensor_model=sensor_model,
        max_time=max_time,
    )
    if map is not None:
        overrides["map"] = map
    table, origin, world = _scenario(scenario, overrides)
    bar = _Progress() if progress else None
    try:
        with tempfile.TemporaryDirectory(prefix="mavguide-") as d:
            out = os.path.join(d, "runs.csv")
            summary = _mavguide.batch(
                table,
                origin,
                world._inner if world is not None else None,
                out,
                protocol=protocol,
                spacing=float(spacing),
                area=_window(area),
                runs=int(runs),
                seed=int(seed),
                min_distance=float(min_distance),
                threads=threads,
                progress=bar,
                agent=agent,
                shard=None if shard is None else (int(shard[0]), int(shard[1])),
            )
            frame = _runs_frame(_read_csv_text(out))
    finally:
        if bar is not None:
            bar.close()
    frame.attrs["summary"] = summary
    return frame


def _flag_fields(
    *,
    guidance: Union[None, str, Table] = None,
    vehicle: Union[None, str, Table],
    sensor: Union[None, str, Table],
    range: Optional[float],
    sensor_model: Optional[str],
    max_time: Optional[float],
) -> Dict[str, Any]:
    """The scenario fields the CLI's flight flags set (`--range` is `sensor.range_m`, ...)."""
    fields: Dict[str, Any] = {}
    for key, value in (("guidance", guidance), ("vehicle", vehicle), ("sensor", sensor)):
        if value is not None:
            fields[key] = _expand(key, value)
    if range is not None:
        fields["sensor"] = dict(fields.get("sensor", {}), range_m=range)
    if sensor_model is not None:
        fields["sensor"] = dict(fields.get("sensor", {}), model=sensor_model)
    if max_time is not None:
        fields["sim"] = {"max_time_s": max_time}
    return fields


def compare(
    scenario: Union[None, PathLike, Table] = None,
    *,
    map: Union[PathLike, World, Sequence[Union[PathLike, World]]],
    guidance: Union[None, str, Agent, Sequence[Any], Mapping[str, Agent]] = None,
    protocol: str = "perimeter",
    spacing: float = 25.0,
    area: Optional[Window] = None,
    runs: int = 64,
    seed: int = 1,
    min_distance: float = 100.0,
    vehicle: Union[None, str, Table] = None,
    sensor: Union[None, str, Table] = None,
    range: Optional[float] = None,
    sensor_model: Optional[str] = None,
    max_time: Optional[float] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Flies the same runs of each map with several guidance modes, as ``mavguide compare``
    does, and returns its runs CSV (``--out``: ``map`` and ``guidance`` first, then ``batch``'s
    columns) as a DataFrame; the summary (``--json``'s object) is in ``.attrs["summary"]``.

    ``map`` is one map or a list (paths or ``World`` objects); ``guidance`` the modes, a list
    or ``"thesis,enhanced"`` (default: every mode). A list may hold your own guidance beside
    the modes (see ``fly``), named in the ``guidance`` column by its ``name`` or ``__name__``,
    or as ``(name, guidance)``; a dict maps names to guidance. The other keyword arguments
    are ``batch``'s."""
    maps = [map] if isinstance(map, (str, os.PathLike, World)) else list(map)
    modes = _entries(guidance)
    overrides = _flag_fields(
        vehicle=vehicle,
        sensor=sensor,
        range=range,
        sensor_model=sensor_model,
        max_time=max_time,
    )
    table, origin, _ = _scenario(scenario, overrides)
    labelled = [
        (m.source, m._inner) if isinstance(m, World) else (os.fspath(m), None) for m in maps
    ]
    bar = _Progress() if progress else None
    try:
        with tempfile.TemporaryDirectory(prefix="mavguide-") as d:
            out = os.path.join(d, "runs.csv")
            summary = _mavguide.compare(
                table,
                origin,
                labelled,
                out,
                guidance=modes,
                protocol=protocol,
                spacing=float(spacing),
                area=_window(area),
                runs=int(runs),
                seed=int(seed),
                min_distance=float(min_distance),
                threads=threads,
                progress=bar,
            )
            frame = _runs_frame(_read_csv_text(out))
    finally:
        if bar is not None:
            bar.close()
    frame.attrs["summary"] = summary
    return frame


def _entries(guidance: Any) -> Optional[List[Any]]:
    """A comparison's entries: modes by name, and Python guidance as (name, guidance)."""
    if guidance is None:
        return None
    if isinstance(guidance, str):
        return [m.strip() for m in guidance.split(",") if m.strip()]
    if isinstance(guidance, Mapping):
        return [
            str(v) if isinstance(v, str) else (str(k), v) for k, v in guidance.items()
        ]
    if _is_agent(guidance):
        return [(_agent_name(guidance), guidance)]
    out: List[Any] = []
    for g in guidance:
        if isinstance(g, str):
            out.append(g)
        elif isinstance(g, tuple) and len(g) == 2 and isinstance(g[0], str):
            out.append(g)
        elif _is_agent(g):
            out.append((_agent_name(g), g))
        else:
            raise InputError(
                f"guidance: expected a mode's name or a Python guidance, got {g!r}"
            )
    return out


def _window(area: Optional[Sequence[float]]) -> Optional[Window]:
    """``(west, south, east, north)`` as floats; the extension checks it as ``--area`` is."""
    if area is None:
        return None
    if len(area) != 4:
        raise InputError(f"area: expected four numbers W,S,E,N, got {list(area)!r}")
    w, s, e, n = (float(x) for x in area)
    return (w, s, e, n)


def _expand(key: str, value: Union[str, Table]) -> Dict[str, Any]:
    return {_SHORTHAND[key]: value} if isinstance(value, str) else dict(value)


from .sweep import sweep  # noqa: E402  (it uses batch, defined above)

# ---------------------------------------------------------------------------------------------
# Gymnasium (docs/python.md "Gymnasium"): `mavguide/UrbanFlight-v0`, registered when gymnasium
# is installed (`pip install ./python[gym]`).

try:
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # pragma: no cover - gymnasium is optional
    pass
else:
    from . import gym

    gym.register()
