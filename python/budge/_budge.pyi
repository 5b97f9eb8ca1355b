"""Type stubs of the compiled module behind ``budge`` (bin frame, metres, float32 points)."""

import enum
import os
from typing import Sequence, Union

import numpy as np
import numpy.typing as npt

MAX_CLUSTERS: int
"""Most clusters a scene holds (the host's capacity, 16)."""
MAX_POINTS: int
"""Most points per cluster a scene holds (1024); the scan path reduces larger clusters."""

PathLike = Union[str, os.PathLike[str]]
Points = npt.ArrayLike
"""An ``(N, 3)`` array of points, any float dtype, any memory order."""

class BudgeError(Exception):
    """Base class of every error budge raises."""

class SceneError(BudgeError):
    """The core refused the bin, the pusher or a cluster (shape, NaN, outside the bin)."""

class CapacityError(SceneError):
    """More clusters, or more points in a cluster, than the capacity; the message says it."""

class ConfigError(BudgeError):
    """A planner parameter out of its range; the message names the field."""

class NoAdmissiblePush(BudgeError):
    """The policy found no push; the message is the planner's reason."""

class NoClusters(NoAdmissiblePush):
    """The scene holds no clusters."""

class TooFewClusters(NoAdmissiblePush):
    """The policy needs more clusters than the scene holds (boundary shear needs two)."""

class ScanError(BudgeError):
    """A scan, bin, extrinsics or intrinsics file is unreadable or refused; names the file."""

class SegmentError(BudgeError):
    """Segmentation found nothing usable, or its parameters are out of range."""

class SimError(BudgeError):
    """The simulator or grasp oracle refused an input (heap file, mesh, parameter)."""

class Bin:
    """The bin: inner floor rectangle and wall height, bin frame, metres."""

    def __init__(self, min: Sequence[float], max: Sequence[float], wall_height: float) -> None: ...
    def __eq__(self, other: object) -> bool: ...
    @property
    def min(self) -> tuple[float, float]:
        """Lower corner (x, y) of the inner floor, metres."""
    @property
    def max(self) -> tuple[float, float]:
        """Upper corner (x, y) of the inner floor, metres."""
    @property
    def wall_height(self) -> float:
        """Wall height above the floor (z = 0), metres."""

class Pusher:
    """The closed parallel-jaw gripper used as a pusher, metres (defaults: YuMi fingers)."""

    def __init__(self, width: float = 0.02, thickness: float = 0.016, height: float = 0.045) -> None: ...
    @property
    def width(self) -> float:
        """Extent across the push direction, metres."""
    @property
    def thickness(self) -> float:
        """Extent along the push direction, metres."""
    @property
    def height(self) -> float:
        """Finger length below the wrist, metres."""

class Proximity(enum.Enum):
    """How the policies measure the distance between two objects."""

    CENTROID = 0
    FOOTPRINT = 1

class TargetAtWall(enum.Enum):
    """Whether a push stops its target short of the walls (STOP, the default) or may drive
    it into them as in the paper (IGNORE); STOP_CHAIN also stops every footprint the target
    pushes ahead of it."""

    STOP = 0
    IGNORE = 1
    STOP_CHAIN = 2

class Policy(enum.Enum):
    """The five push policies of §V, in the core's order."""

    QUASI_RANDOM = 0
    BOUNDARY_SHEAR = 1
    FREE_SPACE = 2
    MAX_CLEARANCE = 3
    CLUSTER_DIFFUSION = 4
    @property
    def label(self) -> str:
        """The name the command line uses (``free_space``, ...)."""
    @staticmethod
    def from_name(name: str) -> Policy:
        """The policy called ``name``; ValueError for any other name."""
    @staticmethod
    def all() -> list[Policy]:
        """Every policy, in the core's order."""

class Config:
    """Planning parameters (metres, radians), each defaulting to the core's value; checked
    when built (``ConfigError`` names a field out of range)."""

    def __init__(
        self,
        *,
        proximity: Proximity = Proximity.FOOTPRINT,
        target_at_wall: TargetAtWall = TargetAtWall.STOP,
        push_length: float = 0.05,
        max_push_length: float = 0.15,
        min_push_travel: float = 0.01,
        standoff: float = 0.01,
        collision_margin: float = 0.003,
        push_height_fraction: float = 0.5,
        min_push_height: float = 0.01,
        max_push_height: float = 0.05,
        free_space_grid: int = 16,
        free_space_refinements: int = 2,
        free_space_lambda: float = 0.5,
        clearance_directions: int = 16,
        search_directions: int = 32,
        min_backward_clearance: float = 0.005,
        cluster_link_gap: float = 0.05,
        max_cluster_size: int = 3,
        quasi_random_attempts: int = 64,
    ) -> None: ...
    proximity: Proximity
    target_at_wall: TargetAtWall
    push_length: float
    max_push_length: float
    min_push_travel: float
    standoff: float
    collision_margin: float
    push_height_fraction: float
    min_push_height: float
    max_push_height: float
    free_space_grid: int
    free_space_refinements: int
    free_space_lambda: float
    clearance_directions: int
    search_directions: int
    min_backward_clearance: float
    cluster_link_gap: float
    max_cluster_size: int
    quasi_random_attempts: int

class Scene:
    """A validated scene: bin, pusher and the objects' point clusters (bin frame, metres)."""

    def __init__(self, bin: Bin, clusters: Sequence[Points], pusher: Pusher | None = None) -> None:
        """``clusters``: ``(N, 3)`` float arrays, any float dtype, C or Fortran order.

        Raises ``SceneError`` (wrong shape, empty, NaN, outside the bin) or ``CapacityError``
        (over ``MAX_CLUSTERS`` clusters or ``MAX_POINTS`` points in one)."""
    @staticmethod
    def load(path: PathLike) -> Scene:
        """Reads a scene JSON file (``budge plan --scene``'s format)."""
    def to_json(self) -> str:
        """The scene as scene JSON text."""
    @property
    def bin(self) -> Bin:
        """The bin."""
    @property
    def pusher(self) -> Pusher:
        """The pusher (the core's default when none was given)."""
    @property
    def clusters(self) -> list[npt.NDArray[np.float32]]:
        """The clusters as ``(N, 3)`` float32 arrays; a push's ``target`` indexes this list."""
    @property
    def object_ids(self) -> list[int] | None:
        """For a simulated heap's scene, the object id of each cluster."""
    def __len__(self) -> int: ...

class Push:
    """A planned linear push, bin frame, metres: lowered at ``start``, moved to ``end``."""

    @property
    def policy(self) -> Policy:
        """The policy that planned it."""
    @property
    def target(self) -> int:
        """Index of the pushed cluster in the scene."""
    @property
    def object_id(self) -> int | None:
        """For a simulated heap's scene, the pushed object's id."""
    @property
    def start(self) -> npt.NDArray[np.float32]:
        """(x, y, z) where the closed gripper is lowered; z is the push height."""
    @property
    def end(self) -> npt.NDArray[np.float32]:
        """(x, y, z) where it stops, same z."""
    @property
    def score(self) -> float:
        """The quantity the policy maximised; larger is better within a policy."""
    @property
    def direction(self) -> npt.NDArray[np.float32]:
        """Unit push direction (x, y)."""
    @property
    def travel_to_contact(self) -> float:
        """Pusher travel from ``start`` to first contact with the target, m."""
    @property
    def candidates(self) -> int:
        """Candidate pushes the policy generated."""
    @property
    def checked(self) -> int:
        """Of those, how many went through the clearance checker."""

PolicyArg = Union[Policy, str]

def plan(
    scene: Scene, policy: PolicyArg | None = None, seed: int = 0, config: Config | None = None
) -> Push | list[Push | NoAdmissiblePush]:
    """Plans a push on ``scene`` (policy default ``free_space``; ``"all"`` for every policy).

    One policy: a ``Push``, or raises ``NoAdmissiblePush`` with the planner's reason. ``"all"``:
    a list in ``Policy.all()`` order of a ``Push`` or the ``NoAdmissiblePush`` instance per
    policy. Runs without the GIL; same bits as ``budge plan``."""

def _plan_seconds_in_rust(
    scene: Scene, policy: Policy, repeats: int, seed: int = 0, config: Config | None = None
) -> float:
    """Benchmark support: seconds per core planning call timed inside Rust."""

class Scan:
    """A point cloud in the camera frame with its camera-to-bin transform and bin."""

    @property
    def points(self) -> npt.NDArray[np.float32]:
        """``(width * height, 3)`` camera-frame points, metres; NaN rows for pixels without a return."""
    @property
    def width(self) -> int:
        """Raster width, pixels (the point count when unorganised)."""
    @property
    def height(self) -> int:
        """Raster height, pixels (1 when unorganised)."""
    @property
    def is_organised(self) -> bool:
        """Whether the cloud is a raster."""
    @property
    def valid_count(self) -> int:
        """Points with a return."""
    @property
    def intrinsics(self) -> tuple[float, float, float, float] | None:
        """``(fx, fy, cx, cy)`` pixels, if known."""
    @property
    def camera_to_bin(self) -> npt.NDArray[np.float64]:
        """4 x 4 rigid camera-to-bin transform."""
    @property
    def bin(self) -> Bin:
        """The bin the scan looks into."""
    @property
    def name(self) -> str:
        """The scan file, or where the scan came from."""
    @property
    def read_ms(self) -> float:
        """Milliseconds spent reading the file."""

class Segmentation:
    """Clusters of a scan (largest first, reduced to ``MAX_POINTS``) with the CLI's counts,
    warnings and stage times."""

    @property
    def clusters(self) -> list[npt.NDArray[np.float32]]:
        """``(N, 3)`` bin-frame points per kept cluster; a push's ``target`` indexes it."""
    @property
    def summaries(self) -> list[dict[str, object]]:
        """Per kept cluster: ``points``, ``kept``, ``centroid`` (m), ``top`` (m)."""
    @property
    def dropped(self) -> list[dict[str, object]]:
        """Clusters past ``MAX_CLUSTERS``, dropped, as in ``summaries``."""
    @property
    def method(self) -> str:
        """``grid``, ``organised`` or ``kdtree``."""
    @property
    def counts(self) -> dict[str, int]:
        """Points after each stage, in order."""
    @property
    def warnings(self) -> list[str]:
        """Warnings as the CLI prints them."""
    @property
    def timings_ms(self) -> dict[str, float]:
        """Milliseconds per stage, in order."""
    def scene(self, pusher: Pusher | None = None) -> Scene:
        """The segmented scene for the planner."""
    @staticmethod
    def defaults() -> dict[str, object]:
        """Every segmentation keyword with its default."""
    def __len__(self) -> int: ...

def read_scan(
    path: PathLike,
    bin: Bin | PathLike,
    *,
    extrinsics: PathLike | npt.ArrayLike | None = None,
    intrinsics: PathLike | tuple[float, float, float, float] | None = None,
    units: str = "auto",
    confidence: PathLike | None = None,
    min_confidence: float | None = None,
) -> Scan:
    """Reads a PLY, PCD or depth TIFF/PNG scan as ``budge plan --cloud`` does; ``ScanError`` names the file."""

def segment(
    scan: Scan,
    *,
    wall_margin: float = 0.005,
    floor_tolerance: float = 0.004,
    above_walls: float = 0.3,
    voxel: float = 0.0,
    cluster_tolerance: float = 0.004,
    min_cluster_area: float = 4e-4,
    min_cluster_size: int | None = None,
    max_cluster_size: int = 10_000_000,
    crease_angle: float = 0.0,
    crease_reach: float = 0.003,
    crease_jump: float = 2.0,
    fragment_reach: float = 0.01,
    crease_small_seed: float = 0.0,
    crease_seam_step: float = 0.5,
    crease_near_jump: float = 0.0,
    crease_fold: float = 60.0,
    method: str = "auto",
) -> Segmentation:
    """Crops, removes the floor, clusters, splits clusters at creases, joins pieces below the minimum within ``fragment_reach`` of a cluster to it, and reduces, as ``budge segment``; ``SegmentError`` if nothing usable."""

def plan_scan(
    path: PathLike,
    bin: Bin | PathLike,
    *,
    extrinsics: PathLike | npt.ArrayLike | None = None,
    intrinsics: PathLike | tuple[float, float, float, float] | None = None,
    units: str = "auto",
    policy: PolicyArg | None = None,
    seed: int = 0,
    config: Config | None = None,
    **segment_params: object,
) -> tuple[Push | list[Push | NoAdmissiblePush], Segmentation]:
    """``budge plan --cloud``: read, segment, plan (policy default ``"all"``)."""

class PushOutcome:
    """What an executed push did."""

    @property
    def displacement(self) -> dict[int, float]:
        """Horizontal displacement per object id that stayed, metres."""
    @property
    def escaped(self) -> list[int]:
        """Ids of objects that left the bin."""
    @property
    def settled(self) -> bool:
        """Whether every object came to rest."""
    @property
    def motion_steps(self) -> int:
        """Simulation steps of the pusher's motion."""
    @property
    def pusher_crossed_wall(self) -> bool:
        """True when the pusher's path crossed a wall."""
    @property
    def report(self) -> str:
        """Settling after the push, as ``budge-sim push`` prints it."""

class BestGrasp:
    """One of a heap's best grasps."""

    @property
    def object_id(self) -> int:
        """Id of the grasped object."""
    @property
    def quality(self) -> float:
        """Robust quality in [0, 1]."""
    @property
    def grasp(self) -> dict[str, object]:
        """The grasp as the oracle's JSON gives it, metres."""

class Quality:
    """The grasp oracle on a heap: Q*_j, Q*_s, Q*_o and the best grasps."""

    @property
    def q_jaw(self) -> float:
        """Q*_j, best parallel-jaw quality."""
    @property
    def q_suction(self) -> float:
        """Q*_s, best suction quality."""
    @property
    def q_overall(self) -> float:
        """Q*_o, the best of both."""
    @property
    def best_jaw(self) -> BestGrasp | None: ...
    @property
    def best_suction(self) -> BestGrasp | None: ...
    @property
    def best_overall(self) -> BestGrasp | None: ...
    @property
    def seed(self) -> int:
        """The oracle's seed."""
    def to_dict(self) -> dict[str, object]:
        """The whole result as ``budge-sim quality --json`` prints it."""

class Heap:
    """A settled heap of objects in a bin (a heap file's contents)."""

    @staticmethod
    def sample(
        seed: int, objects: int | None = None, procedural: bool = False, assets: PathLike | None = None
    ) -> Heap:
        """Samples, drops and settles a heap; same seed, same bits."""
    @staticmethod
    def load(path: PathLike, assets: PathLike | None = None) -> Heap:
        """Reads a heap file."""
    def save(self, path: PathLike) -> None:
        """Writes the heap file."""
    def to_json(self) -> str:
        """The heap file's JSON text."""
    @property
    def seed(self) -> int: ...
    @property
    def object_ids(self) -> list[int]: ...
    @property
    def friction(self) -> float | None: ...
    @property
    def report(self) -> str | None: ...
    def scene(self, pusher: Pusher | None = None) -> Scene:
        """The planner's scene of the heap (ground-truth clusters, ``object_ids`` set)."""
    def push(self, push: Push, pusher: Pusher | None = None) -> tuple[Heap, PushOutcome]:
        """Executes ``push`` and settles: ``(heap_after, outcome)``."""
    def quality(self, seed: int | None = None) -> Quality:
        """The grasp oracle on the heap (seed default the heap's)."""
    def scan(self, camera_seed: int | None = None) -> Scan:
        """The overhead camera's scan of the heap."""
    def __len__(self) -> int: ...
