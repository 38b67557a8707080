"""Finding and reading worlds: the built-in ones by name, world files and ROS map_server maps.

>>> "msu-floor2" in builtin_worlds()
True
>>> load_world("msu-floor2").name
'msu-floor2'
"""

from __future__ import annotations

import re
from pathlib import Path

from dav.world import barn
from dav.world.model import World, WorldError, parse_world
from dav.world.rosmap import world_from_ros_map

DATA_DIR = Path(__file__).parent / "data"


def builtin_worlds() -> list[str]:
    """The names of the worlds drawn after the thesis's figures (the BARN worlds, barn-000 to
    barn-299, are built in too)."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def load_world(name_or_path: str | Path) -> World:
    """A built-in world by name (see :func:`builtin_worlds`; ``barn-NNN`` for the BARN
    worlds) or a world file by path; a ROS map_server YAML (with an ``image`` key) is read as
    an occupancy map."""
    index = barn.index_of(str(name_or_path))
    if index is not None and not Path(name_or_path).exists():
        return barn.barn_world(index)
    path = Path(name_or_path)
    if not path.exists() and (DATA_DIR / f"{name_or_path}.yaml").exists():
        path = DATA_DIR / f"{name_or_path}.yaml"
    if not path.exists():
        raise WorldError(
            f"{name_or_path}: no such world file or built-in world "
            f"(built-in: {', '.join(builtin_worlds())}, barn-000 to barn-299)"
        )
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise WorldError(f"{path}: cannot read the file: {e}") from None
    if re.search(r"^image\s*:", text, re.MULTILINE) and re.search(r"^resolution\s*:", text, re.M):
        return world_from_ros_map(path)
    return parse_world(text, str(path))
