"""Writes python/dav/world/data/barn.npz from the converted BARN worlds, and checks that every
world rebuilt from it equals its world file (obstacles to 1e-9 m, start, goal, benchmark block).

.venv/bin/python tools/pack_barn.py [--worlds ../shared/benchmarks/barn/worlds]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dav.world import barn
from dav.world.model import parse_world

OUT = Path(__file__).resolve().parents[1] / "python" / "dav" / "world" / "data" / "barn.npz"


def by_position(world) -> list[np.ndarray]:
    return sorted((o.polygon for o in world.obstacles), key=lambda p: tuple(p.mean(axis=0)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    default = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "barn" / "worlds"
    ap.add_argument("--worlds", type=Path, default=default)
    args = ap.parse_args()
    worlds = [
        parse_world((args.worlds / f"{barn.name_of(i)}.yaml").read_text(), barn.name_of(i))
        for i in range(barn.COUNT)
    ]
    masks, lengths = [], []
    for w in worlds:
        centres = np.array([o.polygon.mean(axis=0) for o in w.obstacles]) - barn.SHIFT
        masks.append(barn.lattice_mask(centres, w.name))
        lengths.append(w.benchmarks["barn"]["path_length_m"])
    packed = np.packbits(np.array(masks), axis=-1)
    np.savez_compressed(OUT, masks=packed, path_length_m=np.array(lengths))
    barn._packed.cache_clear()
    for i, w in enumerate(worlds):
        r = barn.barn_world(i)
        assert len(r.obstacles) == len(w.obstacles), w.name
        for a, b in zip(by_position(r), by_position(w), strict=True):  # a set: order aside
            np.testing.assert_allclose(a, b, atol=1e-9, err_msg=w.name)
        np.testing.assert_allclose(r.walls[0], w.walls[0], atol=1e-12)
        assert (r.start, r.goals, r.size) == (w.start, w.goals, w.size), w.name
        assert r.benchmarks == w.benchmarks, (r.benchmarks, w.benchmarks)
    print(f"{OUT}: {OUT.stat().st_size} bytes; all {barn.COUNT} worlds rebuilt as their files")


if __name__ == "__main__":
    main()
