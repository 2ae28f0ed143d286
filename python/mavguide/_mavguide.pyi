"""Types of the compiled extension (crates/mavguide-py); use the `mavguide` package's API."""

import numpy as np
from typing import Any, Dict, List, Optional, Protocol, Sequence, Tuple

class _Progress(Protocol):
    def start(self, total: int) -> None: ...
    def tick(self) -> None: ...

class World:
    @staticmethod
    def load(
        path: str,
        *,
        origin: Optional[Tuple[float, float]] = None,
        max_segment: Optional[float] = None,
        bbox: Optional[Tuple[float, float, float, float]] = None,
        merge_gap: Optional[float] = None,
        allow_truncated: bool = False,
    ) -> World: ...
    @staticmethod
    def from_geojson_text(
        text: str,
        label: str,
        *,
        origin: Optional[Tuple[float, float]] = None,
        max_segment: Optional[float] = None,
    ) -> World: ...
    @staticmethod
    def from_rings(
        buildings: List[List[List[Tuple[float, float]]]],
        walls: List[List[Tuple[float, float]]],
        label: str,
        *,
        max_segment: Optional[float] = None,
    ) -> World: ...
    @property
    def source(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def bounds(self) -> Tuple[float, float, float, float]: ...
    @property
    def area(self) -> Optional[Tuple[float, float, float, float]]: ...
    @property
    def obstacle_count(self) -> int: ...
    @property
    def building_count(self) -> int: ...

class Flight:
    def report(self) -> Dict[str, Any]: ...
    def write_trajectory_csv(self, path: str) -> None: ...
    def trajectory_columns(self, text: List[str]) -> Dict[str, Any]: ...
    def picture(
        self,
        path: str,
        *,
        size: Optional[Tuple[int, int]] = None,
        zoom: Optional[Tuple[float, float, float, float]] = None,
        endpoints: bool = False,
        title: Optional[str] = None,
    ) -> bytes: ...
    def html_report(self) -> str: ...
    def world(self) -> World: ...
    @property
    def by_agent(self) -> bool: ...

class Observation:
    t_s: float
    position: Tuple[float, float]
    heading_rad: float
    yaw_rate_rps: float
    target: Tuple[float, float]
    target_distance_m: float
    target_bearing_rad: float
    target_radius_m: float
    wind: Tuple[float, float]
    max_yaw_rate_rps: float
    ranges: Optional[np.ndarray]
    ray_offsets_rad: Optional[np.ndarray]
    line_of_sight_m: Optional[float]
    direct_path_m: Optional[float]
    line_of_sight_wall: Optional[Tuple[Tuple[float, float], Tuple[float, float]]]
    direct_path_wall: Optional[Tuple[Tuple[float, float], Tuple[float, float]]]

class FlightEnvs:
    def __init__(
        self,
        table: Dict[str, Any],
        origin: str,
        world: Optional[World],
        num_envs: int,
        *,
        starts: str,
        area: Optional[Tuple[float, float, float, float]],
        spacing: float,
        min_distance: float,
        rewards: Tuple[float, float, float, float],
        record: bool,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def rays(self) -> int: ...
    @property
    def range_m(self) -> float: ...
    @property
    def max_yaw_rate_rps(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def max_time_s(self) -> float: ...
    @property
    def obs_size(self) -> int: ...
    def seed(self, index: int, seed: int) -> None: ...
    def reset(self, index: int, obs: np.ndarray) -> None: ...
    def step(
        self,
        actions: np.ndarray,
        obs: np.ndarray,
        rewards: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
    ) -> None: ...
    def outcome(self, index: int) -> Optional[str]: ...
    def t_s(self, index: int) -> float: ...
    def picture(self, index: int, size: Tuple[int, int]) -> np.ndarray: ...

def read_scenario(path: str) -> Dict[str, Any]: ...
def fly(
    table: Dict[str, Any],
    origin: str,
    world: Optional[World] = None,
    agent: Optional[Any] = None,
) -> Flight: ...
def batch(
    table: Dict[str, Any],
    origin: str,
    world: Optional[World],
    out: str,
    *,
    protocol: str,
    spacing: float,
    area: Optional[Tuple[float, float, float, float]],
    runs: int,
    seed: int,
    min_distance: float,
    threads: Optional[int],
    progress: Optional[_Progress] = None,
    agent: Optional[Any] = None,
    shard: Optional[Tuple[int, int]] = None,
) -> Dict[str, Any]: ...
def compare(
    table: Dict[str, Any],
    origin: str,
    maps: Sequence[Tuple[str, Optional[World]]],
    out: str,
    *,
    guidance: Optional[List[Any]],
    protocol: str,
    spacing: float,
    area: Optional[Tuple[float, float, float, float]],
    runs: int,
    seed: int,
    min_distance: float,
    threads: Optional[int],
    progress: Optional[_Progress] = None,
) -> Dict[str, Any]: ...
def max_threads() -> int: ...
