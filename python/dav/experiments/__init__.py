"""Every experiment of the dissertation, re-runnable: ``dav experiment NAME``.

Each module holds one experiment as ``run(ctx) -> Report`` (see :mod:`.runner`).
"""

from dav.experiments import (
    architecture_types,
    attention,
    barn,
    base_circle,
    corner,
    crowd,
    ihdr_cross,
    joint_control,
    navigate,
    planner_costs,
    wall_following,
)

EXPERIMENTS = {
    "architecture-types": architecture_types.run,
    "attention": attention.run,
    "barn": barn.run,
    "base-circle": base_circle.run,
    "corner": corner.run,
    "crowd": crowd.run,
    "ihdr-cross": ihdr_cross.run,
    "joint-control": joint_control.run,
    "navigate": navigate.run,
    "planner-costs": planner_costs.run,
    "wall-following": wall_following.run,
}

__all__ = ["EXPERIMENTS"]
