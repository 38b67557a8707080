"""The simulated world: maps, the SICK laser, walking people and the robot's base.

The world knows nothing about learning.
"""

from dav.world.load import builtin_worlds, load_world
from dav.world.model import (
    Obstacle,
    Person,
    World,
    WorldError,
    parse_world,
)

__all__ = [
    "Obstacle",
    "Person",
    "World",
    "WorldError",
    "builtin_worlds",
    "load_world",
    "parse_world",
]
