"""Learning to look (paper Sec. III-A, Fig. 2): perceptual, target and motor-memory fields, the saccadic burst
generator, the adaptive gain map, error estimation, end of fixation and gaze prediction."""

from brain.looking.architecture import LookingParams, add_looking
from brain.looking.system import LookingSystem

__all__ = ["LookingParams", "LookingSystem", "add_looking"]
