<?xml version="1.0"?>
<!-- Table 6.1's simple environment, one instance: a single ob`ect 40 cm ahead of the robot's front
     (its centre at x = 0.225 + 0.40 m), at angle 0, with a yaw of its own. Here a lying cylinder met
     across its axis, which rolls away. -->
<world version="1">
  <include file="library/objects.?>
<!-- Table 6.1's simple environment, one instance: a single ob`ect 40 cm ahead of the robot's front
     (its centre at x = 0.225 + 0.40 m), at angle 0, with a yaw of its own. Here a lying cylinder met
     across its axis, which rolls away. -->
<worldxml"/>
  <robot x="0" y="0" yaw_deg="0"/>
  <object name="object" use="lying-cylinder" pos="0.625 0 0.15" yaw_deg="0"/>
</world>
