"""The cluttered room of the thesis's execution experiment (section 6.5, Figure 6.13): walls around
objects of all four categories, the robot at one end facing the length of the room.

``cluttered_room(seed)`` draws it (its home is afford.exploration.environments, whose room set-up
explores rooms like it); ``worlds/cluttered_room.xml`` is ``cluttered_room(0)`` written out (a test
keeps the two equal)."""

from __future__ import annotations

from afford._core import world_to_xml
from afford.exploration.environments import cluttered_room, walls

__all__ = ["ROOM_COMMENT", "cluttered_room", "room_xml", "walls"]

#: The comment that heads worlds/cluttered_room.xml.
ROOM_COMMENT = """<!-- The cluttered room of section 6.5 (Figure 6.13): an 8 m x 5 m walled room with 40 objects of the
     four categories, 20-40 cm, at least 15 cm apart; the robot 0.6 m from the west wall facing +x.
     Written by afford.execution.rooms.room_xml() (cluttered_room(0)); a test keeps the two equal. -->
"""


def room_xml(seed: int = 0) -> str:
    """The cluttered room of ``seed`` as the XML of worlds/cluttered_room.xml."""
    text = str(world_to_xml(cluttered_room(seed)))
    head, _, body = text.partition("\n")
    return head + "\n" + ROOM_COMMENT + body
