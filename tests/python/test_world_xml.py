"""The XML world format from Python: bad files raise WorldFormatError naming file:line, shipped
worlds load and round-trip exactly. (tests/cpp/world_xml_test.cpp covers every rejection case.)"""

from __future__ import annotations

from pathlib import Path

import pytest

import afford
from afford import WorldFormatError


@pytest.mark.parametrize("body,expected", [
    ('<teapot/>', "unknown element <teapot>"),
    ('<object name="b" shape="box" size="1 1 1" pos="3 0 .5" density="1" colour="1 0 0"/>',
     "unknown attribute 'colour'"),
    ('<object name="b" shape="box" pos="3 0 .5" density="1"/>', "needs the attribute 'size'"),
    ('<object name="b" shape="box" size="a b c" pos="3 0 .5" density="1"/>', "'size' must be 3"),
    ('<object name="b" shape="sphere" radius="nan" pos="3 0 .5" density="1"/>', "'radius' must be 1 finite"),
    ('<object name="b" shape="sphere" radius="inf" pos="3 0 .5" density="1"/>', "'radius' must be 1 finite"),
    ('<object name="b" shape="sphere" radius="-1" pos="3 0 .5" density="1"/>', "positive length"),
    ('<object name="b" shape="sphere" radius="0" pos="3 0 .5" density="1"/>', "positive length"),
    ('<object name="b" shape="torus" radius="1" pos="3 0 .5" density="1"/>', "expected one of box, sphere"),
    ('<include file="../escape.xml"/>', "escapes the world's folder"),
])
def test_bad_worlds_name_file_line_and_expectation(tmp_path: Path, body: str, expected: str) -> None:
    path = tmp_path / "bad.xml"
    path.write_text(f'<world version="1">\n{body}\n</world>\n')
    with pytest.raises(WorldFormatError, match="bad.xml:2: ") as err:
        afford.load_world_xml(str(path))
    assert expected in str(err.value)
    assert issubclass(WorldFormatError, ValueError)


def test_include_cycle(tmp_path: Path) -> None:
    (tmp_path / "a.xml").write_text('<library version="1"><include file="b.xml"/></library>')
    (tmp_path / "b.xml").write_text('<library version="1"><include file="a.xml"/></library>')
    (tmp_path / "w.xml").write_text('<world version="1"><include file="a.xml"/></world>')
    with pytest.raises(WorldFormatError, match="include cycle"):
        afford.load_world_xml(str(tmp_path / "w.xml"))


@pytest.mark.parametrize("name", ["empty_arena", "simple_arena", "complex_arena"])
def test_shipped_worlds_round_trip_through_files(tmp_path: Path, name: str) -> None:
    spec = afford.load_world_xml(str(afford.world_path(name)))
    out = tmp_path / f"{name}.xml"
    afford.save_world_xml(spec, str(out))
    assert afford.load_world_xml(str(out)) == spec
    world = afford.World(spec)
    assert afford.World(world.spec()).spec() == spec


def test_complex_arena_is_table_6_1() -> None:
    """Ten objects of the four categories, 20-40 cm, in the frontal +-90 deg, 20-170 cm from the body."""
    import math

    spec = afford.load_world_xml(str(afford.world_path("complex_arena")))
    assert len(spec.objects) == 10
    assert {o.label for o in spec.objects} <= {"box", "sphere", "upright-cylinder", "lying-cylinder"}
    for o in spec.objects:
        x, y, _ = o.pose.position
        assert x > 0
        assert 0.2 <= math.hypot(x, y) <= 0.225 + 1.7
        shape = o.shapes[0]
        sizes = list(shape.dims) if shape.type == afford.ShapeType.BOX else [2 * shape.dims[0]]
        if shape.type == afford.ShapeType.CYLINDER:
            sizes.append(shape.dims[1])
        assert all(0.2 <= s <= 0.4 for s in sizes), (o.name, sizes)


def test_unknown_world_name_lists_the_shipped_ones() -> None:
    with pytest.raises(FileNotFoundError, match="complex_arena"):
        afford.world_path("no_such_world")


def test_the_library_is_the_one_home_of_each_categorys_material_and_colour() -> None:
    """afford.objects builds its specs from worlds/library/objects.xml's templates, so an object made
    in Python and one made from the library in XML are the same material and colour."""
    from afford import objects

    arena = afford.load_world_xml(str(afford.world_path("complex_arena")))
    made = {"box": objects.box("b", (0.3, 0.3, 0.3), 1, 0), "sphere": objects.sphere("s", 0.3, 1, 0),
            "upright-cylinder": objects.cylinder("c", 0.3, 0.3, 1, 0),
            "lying-cylinder": objects.lying_cylinder("l", 0.3, 0.3, 1, 0)}
    assert {o.label for o in arena.objects} >= set(made)  # every category is in the arena
    for o in arena.objects:
        if o.label in made:
            m = made[o.label]
            assert (list(o.color), o.density, o.friction, o.fixed) == (list(m.color), m.density, m.friction, m.fixed)
    assert objects.CONCRETE_DENSITY == 2400.0 and objects.OBJECT_FRICTION == 0.6  # the thesis's concrete
    assert objects.wall("w", (1.0, 0.1, 0.5), 0, 0).fixed and objects.COLOURS["wall"] == (0.75, 0.75, 0.75)


def test_a_document_type_declaration_is_refused(tmp_path: Path) -> None:
    """A DOCTYPE with entities used to be accepted, and its unexpanded entity became an object's
    name ("&lol9;")."""
    path = tmp_path / "lol.xml"
    path.write_text('<?xml version="1.0"?>\n<!DOCTYPE world [<!ENTITY lol9 "lol">]>\n<world version="1">\n'
                    '<object name="&lol9;" shape="sphere" radius="0.1" pos="1 0 0.1" density="100"/>\n</world>\n')
    with pytest.raises(WorldFormatError, match="lol.xml:2: a <!DOCTYPE...> declaration: world files declare no "
                                               "document type or entities"):
        afford.load_world_xml(str(path))
    path.write_text('<?xml version="1.0"?>\n<!-- a comment is fine -->\n<world version="1">\n</world>\n')
    assert afford.load_world_xml(str(path)).objects == []
