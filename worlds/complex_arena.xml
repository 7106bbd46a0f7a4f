<?xml version="1.0"?>
<!-- Table 6.1's complex environment, one instance: ten objects of random category, size (20-40 cm),
     yaw and place in the robot's frontal +-90 deg, 20-170 cm from its body, none touching another.
     This is also the world `afford demo` drives the seven behaviours in. -->
<world version="1">
  <include file="library/objects.xml"/>
  <robot x="0" y="0" yaw_deg="0"/>
  <object name="lying-cylinder-0" use="lying-cylinder" pos="0.385 -1.693 0.156" yaw_deg="116.3">
    <shape type="cylinder" radius="0.156" length="0.214" rpy_deg="90 0 0"/>
  </object>
  <object name="sphere-1" use="sphere" radius="0.195" pos="0.528 -0.664 0.195" yaw_deg="69.0"/>
  <object name="lying-cylinder-2" use="lying-cylinder" pos="0.841 -1.154 0.132" yaw_deg="76.1">
    <shape type="cylinder" radius="0.132" length="0.273" rpy_deg="90 0 0"/>
  </object>
  <object name="lying-cylinder-3" use="lying-cylinder" pos="1.163 0.697 0.110" yaw_deg="70.8">
    <shape type="cylinder" radius="0.11" length="0.221" rpy_deg="90 0 0"/>
  </object>
  <object name="sphere-4" use="sphere" radius="0.183" pos="0.535 0.049 0.183" yaw_deg="112.2"/>
  <object name="box-5" use="box" size="0.363 0.366 0.318" pos="1.275 -0.173 0.159" yaw_deg="185.1"/>
  <object name="upright-cylinder-6" use="upright-cylinder" radius="0.125" length="0.337" pos="0.414 0.784 0.169" yaw_deg="112.1"/>
  <object name="upright-cylinder-7" use="upright-cylinder" radius="0.197" length="0.235" pos="0.134 -1.132 0.117" yaw_deg="40.2"/>
  <object name="upright-cylinder-8" use="upright-cylinder" radius="0.13" length="0.246" pos="0.468 1.411 0.123" yaw_deg="335.5"/>
  <object name="upright-cylinder-9" use="upright-cylinder" radius="0.125" length="0.235" pos="1.076 1.490 0.117" yaw_deg="24.9"/>
</world>
