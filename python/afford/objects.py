"""Object specs for the four categories of the thesis (section 5.2), resting on the ground.

Every category is made of the same material, so that shape alone separates them: concrete of
``CONCRETE_DENSITY`` kg/m^3 with Coulomb friction ``OBJECT_FRICTION``. The material and colour of
each category come from its template in ``worlds/library/objects.xml``, their one home; the
functions here give the shape, size and pose. The category is written to ``ObjectSpec.label`` for
reports; physics never reads it.
"""

from __future__ import annotations

import functools
import math

from afford._core import ObjectSpec, Pose, Shape, ShapeType, parse_world_xml
from afford.worlds import worlds_dir

CATEGORY_TEMPLATES = ("box", "sphere", "upright-cylinder", "lying-cylinder", "wall")


@functools.lru_cache(maxsize=1)
def templates() -> dict[str, ObjectSpec]:
    """Each template of worlds/library/objects.xml as the library defines it (read once)."""
    objects = "".join(f'<object name="{n}" use="{n}" pos="{4 * k} 40 1"/>' for k, n in enumerate(CATEGORY_TEMPLATES))
    text = f'<world version="1"><include file="library/objects.xml"/>{objects}</world>'
    spec = parse_world_xml(text, str(worlds_dir() / "templates.xml"))
    return {o.name: o for o in spec.objects}


#: kg/m^3, the density of concrete; heavy enough that Kurt3D cannot slide a 20 cm object.
CONCRETE_DENSITY: float = templates()["box"].density
#: Coulomb friction of objects (a contact's coefficient is the geometric mean of both sides).
OBJECT_FRICTION: float = templates()["box"].friction
#: The colour each category is drawn in (r, g, b in [0, 1]); pictures only.
COLOURS: dict[str, tuple[float, ...]] = {n: tuple(float(c) for c in t.color) for n, t in templates().items()}


def _spec(name: str, label: str, shape: Shape, x: float, y: float, z: float, yaw: float, density: float) -> ObjectSpec:
    template = templates()[label]
    spec = ObjectSpec()
    spec.name = name
    spec.label = label
    spec.shapes = [shape]
    spec.pose = Pose.from_rpy([x, y, z], 0.0, 0.0, yaw)
    spec.density = density
    spec.friction = template.friction
    spec.color = list(template.color)
    spec.fixed = template.fixed
    spec.validate()
    return spec


def box(name: str, size: tuple[float, float, float], x: float, y: float, yaw: float = 0.0,
        density: float = CONCRETE_DENSITY) -> ObjectSpec:
    """A box of side lengths ``size`` (m) standing on the ground at (x, y), turned by ``yaw`` (rad)."""
    return _spec(name, "box", Shape(ShapeType.BOX, list(size)), x, y, size[2] / 2, yaw, density)


def sphere(name: str, diameter: float, x: float, y: float, yaw: float = 0.0,
           density: float = CONCRETE_DENSITY) -> ObjectSpec:
    """A sphere of ``diameter`` (m) resting on the ground at (x, y)."""
    r = diameter / 2
    return _spec(name, "sphere", Shape(ShapeType.SPHERE, [r, 0.0, 0.0]), x, y, r, yaw, density)


def cylinder(name: str, diameter: float, height: float, x: float, y: float, yaw: float = 0.0,
             density: float = CONCRETE_DENSITY) -> ObjectSpec:
    """An upright cylinder standing on the ground at (x, y)."""
    return _spec(name, "upright-cylinder", Shape(ShapeType.CYLINDER, [diameter / 2, height, 0.0]),
                 x, y, height / 2, yaw, density)


def lying_cylinder(name: str, diameter: float, length: float, x: float, y: float, yaw: float = 0.0,
                   density: float = CONCRETE_DENSITY) -> ObjectSpec:
    """A cylinder lying on the ground at (x, y); at ``yaw`` = 0 its axis lies along y (across the
    robot's forward direction), and ``yaw`` turns the axis about the vertical."""
    axis_on_y = Pose.from_rpy([0.0, 0.0, 0.0], math.pi / 2, 0.0, 0.0)
    shape = Shape(ShapeType.CYLINDER, [diameter / 2, length, 0.0], axis_on_y)
    return _spec(name, "lying-cylinder", shape, x, y, diameter / 2, yaw, density)


def wall(name: str, size: tuple[float, float, float], x: float, y: float, yaw: float = 0.0) -> ObjectSpec:
    """A fixed wall segment (a box attached to the world) of side lengths ``size`` (m) standing at (x, y)."""
    return _spec(name, "wall", Shape(ShapeType.BOX, list(size)), x, y, size[2] / 2, yaw, CONCRETE_DENSITY)
