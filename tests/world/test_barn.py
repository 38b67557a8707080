"""The BARN worlds shipped in the package, and the importer of the-barn-challenge's files."""

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from dav.cli import app
from dav.world import WorldError, barn, load_world, parse_world

runner = CliRunner()


def test_all_300_worlds_come_from_the_package_as_the_benchmark_describes_them():
    lengths = []
    for i in range(barn.COUNT):
        w = load_world(f"barn-{i:03d}")
        assert w.name == f"barn-{i:03d}" and w.benchmarks["barn"]["index"] == i
        assert 181 <= len(w.obstacles) <= 365  # the README's range
        centres = np.array([o.polygon.mean(axis=0) for o in w.obstacles]) - barn.SHIFT
        mask = barn.lattice_mask(centres, w.name)
        # side walls: the first and last columns, all 64 rows; the entrance's bottom row
        assert mask[:, 0].all() and mask[:, -1].all() and mask[0, :].all()
        assert w.start == (3.25, 4.0, 1.57) and w.goals == {"G1": (3.25, 14.0)}
        lengths.append(w.benchmarks["barn"]["path_length_m"])
    assert min(lengths) == pytest.approx(10.05, abs=0.01)
    assert max(lengths) == pytest.approx(13.74, abs=0.01)


def test_a_rebuilt_world_has_the_converted_files_geometry():
    w = barn.barn_world(0)
    # the first cylinder of barn-000.yaml, and its path length, as converted
    first = min(w.obstacles, key=lambda o: (o.polygon[:, 1].mean(), -o.polygon[:, 0].mean()))
    np.testing.assert_allclose(first.polygon[0], [5.5026, 1.075])
    np.testing.assert_allclose(first.polygon[3], [5.425, 1.1526])
    assert w.benchmarks["barn"]["path_length_m"] == 13.5923
    # each 12-gon is circumscribed about its 0.075 m cylinder: vertices at 0.075 / cos 15 deg
    r = np.hypot(*(first.polygon - first.polygon.mean(axis=0)).T)
    np.testing.assert_allclose(r, 0.075 / math.cos(math.radians(15)), atol=1e-4)
    np.testing.assert_allclose(w.walls[0], [[0, 0], [6.5, 0], [6.5, 16], [0, 16], [0, 0]])


def test_a_world_written_out_reads_back_the_same_and_fits_the_jackal():
    w = barn.barn_world(42)
    again = parse_world(barn.world_yaml(w), "barn-042.yaml")  # refuses a blocked start or goal
    assert again.benchmarks == w.benchmarks and again.start == w.start
    for a, b in zip(w.obstacles, again.obstacles, strict=True):
        np.testing.assert_array_equal(a.polygon, b.polygon)


SDF = """<?xml version="1.0"?>
<sdf version="1.6"><world name="default">
  <model name="ground_plane"><pose>0 0 0 0 0 0</pose></model>
  {models}
</world></sdf>
"""


def write_checkout(root, index, cylinders, path_cells):
    """A the-barn-challenge checkout holding one world, written by hand."""
    folder = root / "jackal_helper" / "worlds" / "BARN"
    (folder / "path_files").mkdir(parents=True)
    models = "\n".join(
        f'<model name="unit_cylinder_{k}"><pose>{x} {y} 0.5 0 0 0</pose></model>'
        for k, (x, y) in enumerate(cylinders)
    )
    (folder / f"world_{index}.world").write_text(SDF.format(models=models))
    np.save(folder / "path_files" / f"path_{index}.npy", np.array(path_cells))
    return folder


def test_import_barn_converts_gazebo_worlds_and_paths(tmp_path):
    # three cylinders: column 0 row 0, column 2 row 1, column 29 row 63
    cylinders = [(-0.075, 0.075), (-0.375, 0.225), (-4.425, 9.525)]
    path = [[15, 0], [15, 66]]  # Gazebo (-2.325, 5.075) and (-2.325, 14.975)
    write_checkout(tmp_path / "repo", 7, cylinders, path)
    result = runner.invoke(
        app, ["world", "import-barn", str(tmp_path / "repo"), str(tmp_path / "out")]
    )
    assert result.exit_code == 0, result.output
    assert "1 BARN worlds written" in result.output
    w = load_world(tmp_path / "out" / "barn-007.yaml")
    centres = sorted(tuple(np.round(o.polygon.mean(axis=0), 4)) for o in w.obstacles)
    assert centres == sorted([(5.425, 1.075), (5.125, 1.225), (1.075, 10.525)])
    # start (-2.25, 3) -> (-2.325, 5.075) -> (-2.325, 14.975) -> goal (-2.25, 13), by hand:
    expected = math.hypot(0.075, 2.075) + 9.9 + math.hypot(0.075, 1.975)
    assert w.benchmarks["barn"]["path_length_m"] == pytest.approx(expected, abs=1e-4)


def test_import_barn_names_what_it_cannot_convert(tmp_path):
    write_checkout(tmp_path / "repo", 3, [(-0.1, 0.075)], [[0, 0]])  # 2.5 cm off the lattice
    with pytest.raises(WorldError, match=r"world_3.world: a cylinder at \(-0.1, 0.075\) is off"):
        barn.import_barn(tmp_path / "repo", tmp_path / "out")
    with pytest.raises(WorldError, match="no BARN world_N.world files"):
        barn.import_barn(tmp_path / "empty", tmp_path / "out")
    result = runner.invoke(app, ["world", "import-barn", str(tmp_path / "empty"), str(tmp_path)])
    assert result.exit_code == 2 and "dav: error:" in result.output and "CHECKOUT" in result.output


def test_barn_worlds_by_name_and_their_errors(tmp_path):
    assert load_world("barn-299").benchmarks["barn"]["index"] == 299
    with pytest.raises(WorldError, match="barn-300: no such world"):
        load_world("barn-300")
    result = runner.invoke(app, ["world", "show", "barn-000", "--out", str(tmp_path / "b.png")])
    assert result.exit_code == 0 and (tmp_path / "b.png").stat().st_size > 10_000
    result = runner.invoke(app, ["experiment", "barn", "--worlds", str(tmp_path)])
    assert result.exit_code == 2 and "has no barn-000.yaml" in result.output
    result = runner.invoke(app, ["experiment", "navigate", "--worlds", str(tmp_path)])
    assert result.exit_code == 2 and "only barn takes a world folder" in result.output
