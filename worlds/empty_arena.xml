<?xml version="1.0"?>
<!-- The robot alone in an 8 m x 8 m walled arena. -->
<world version="1">
  <include file="library/walls.xml"/>
  <robot x="0" y="0" yaw_deg="0"/>
  <object name="wall-north" use="wall" size="8.2 0.1 0.5" pos="0 4.05 0.25"/>
  <object name="wall-south" use="wall" size="8.2 0.1 0.5" pos="0 -4.05 0.25"/>
  <object name="wall-east" use="wall" size="0.1 8 0.5" pos="4.05 0 0.25"/>
  <object name="wall-west" use="wall" size="0.1 8 0.5" pos="-4.05 0 0.25"/>
</world>
