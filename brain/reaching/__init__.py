"""Learning to reach (paper Sec. III-B..D): gaze and hand fields, the 4-D gaze -> hand map, the arm's heading
dynamics, and the behavioural organisation that sequences looking, reaching and learning."""

from brain.reaching.architecture import ReachingParams, add_reaching
from brain.reaching.arm import ArmParams, HeadingDynamics, Obstacle
from brain.reaching.goals import GRID_SPACING_RANGE, grid_goals
from brain.reaching.organisation import OrganisationParams, add_organisation
from brain.reaching.system import ReachingSystem

__all__ = [
    "ArmParams",
    "HeadingDynamics",
    "Obstacle",
    "OrganisationParams",
    "ReachingParams",
    "ReachingSystem",
    "add_organisation",
    "add_reaching",
    "GRID_SPACING_RANGE",
    "grid_goals",
]
