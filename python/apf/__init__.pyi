"""Typed stubs of apf's Python bindings."""

from typing import Optional, Sequence

class ApfError(Exception):
    """Anything apf refuses."""

class PddlError(ApfError):
    """PDDL that does not parse or check."""

    diagnostics: list[str]
    """Each fault, `file:line:col: error: headline (label)`."""

class InputError(ApfError):
    """Unreadable files or bad data (an image, a camera, a scene)."""

class UnsupportedError(ApfError):
    """A construct the planner or the heuristic does not support."""

class PlanResult:
    outcome: str
    """`solved`, `unsolvable`, `incomplete`, `out-of-time` or `out-of-memory`."""
    exit_code: int
    """Fast Downward's exit code for the outcome: 0, 11, 12, 23, 22."""
    steps: list[str]
    """`(action arg ...)` each; empty unless solved."""
    cost: float
    heuristic: str
    search: str
    expanded: int
    text: str
    """The plan in IPC format, cost line included."""

class Validation:
    valid: bool
    cost: Optional[float]
    steps: Optional[int]
    fault: Optional[str]
    """The first failing step and exactly why, for an invalid plan."""
    def __bool__(self) -> bool: ...

class Estimate:
    map_graph: str
    probability: float
    converged: bool
    good_fit: bool
    hypotheses: list[tuple[str, float]]
    """Graph hypotheses with their probabilities, the MAP first."""
    poses: dict[str, tuple[float, float, float]]
    """World position of each object's base centre, metres."""
    spreads: dict[str, float]
    """Each object's position spread (standard deviation), metres."""
    pddl: str
    """The MAP state as a tabletop problem, ready for `plan`."""

class Scene:
    @staticmethod
    def read(problem: str) -> Scene:
        """A tabletop problem (PDDL text or a path) as a scene."""
    @property
    def name(self) -> str: ...
    @property
    def objects(self) -> list[str]: ...
    @property
    def relations(self) -> dict[str, tuple[str, str]]:
        """`{"block1": ("on", "block2"), ...}`."""
    def write(self, poses: bool = True) -> str:
        """The scene as a tabletop problem; `poses=False` for planners without numbers."""
    def render_depth(
        self, camera_file: Optional[str] = None, ideal: bool = False, seed: int = 0
    ) -> list[list[int]]:
        """The depth image the camera sees, millimetres (0 = no reading), row by row; through
        the simulated Kinect unless `ideal`."""
    def to_json(self) -> str: ...

def plan(
    domain: str,
    problem: str,
    search: str = "astar",
    heuristic: Optional[str] = None,
    time_limit: Optional[float] = None,
    weight: int = 5,
) -> PlanResult:
    """Plans a task. search: astar, wastar, gbfs, lazy-gbfs, bfs; heuristic: lmcut, lmcount,
    lmcp-uniform, lmcp-optimal, hmax, hadd, ff, goal-count, blind (default lmcut, or hmax with
    conditional effects)."""

def validate(domain: str, problem: str, plan: str) -> Validation:
    """Validates a plan (IPC text or a path) as VAL does."""

def estimate(
    depth: object,
    objects: Sequence[str],
    camera_file: Optional[str] = None,
    optional: Sequence[str] = ...,
    held: Sequence[str] = ...,
    robot: str = "pr2",
    particles: int = 100,
    max_iterations: int = 30,
    seed: int = 0,
    downsample: int = 4,
) -> Estimate:
    """The scene graph from a depth image: a 2-D numpy array, uint16 millimetres or float32
    metres, at the camera's resolution (default the bundled Kinect, 640 x 480). Objects are
    `name` (geometry from the name: block1 -> block-6cm) or `name:geometry`."""
