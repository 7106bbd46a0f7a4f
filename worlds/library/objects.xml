<?xml version="1.0"?>
<!-- The four object categories of the thesis (section 5.2), as templates: the one home of their
     material and colour (afford.objects builds its specs from these templates). All share one material:
     concrete, 2400 kg/m^3, Coulomb friction 0.6, so that no category differs in anything but shape.
     Dimensions are the middle of Table 6.1's 20-40 cm range; objects override them. -->
<library version="1">
  <template name="box" label="box" shape="box" size="0.3 0.3 0.3" density="2400" friction="0.6" color="0.72 0.55 0.35"/>
  <template name="sphere" label="sphere" shape="sphere" radius="0.15" density="2400" friction="0.6" color="0.85 0.33 0.31"/>
  <template name="upright-cylinder" label="upright-cylinder" shape="cylinder" radius="0.15" length="0.3" density="2400" friction="0.6" color="0.33 0.47 0.75"/>
  <!-- Lying on the ground: the cylinder's axis is turned from z onto y by the shape's offset, so an
       object's yaw_deg turns the axis about the vertical. -->
  <template name="lying-cylinder" label="lying-cylinder" density="2400" friction="0.6" color="0.40 0.70 0.42">
    <shape type="cylinder" radius="0.15" length="0.3" rpy_deg="90 0 0"/>
  </template>
  <!-- A fixed wall segment (the cluttered room's walls); objects give its size. -->
  <template name="wall" label="wall" shape="box" size="1 0.1 0.5" density="2400" friction="0.6" fixed="true" color="0.75 0.75 0.75"/>
  <!-- A composite: a stool of a seat on three legs, one rigid body. -->
  <template name="stool" label="stool" density="700" friction="0.5" color="0.55 0.40 0.25">
    <shape type="cylinder" radius="0.18" length="0.03" pos="0 0 0.435"/>
    <shape type="capsule" radius="0.015" length="0.39" pos="0.12 0 0.21"/>
    <shape type="capsule" radius="0.015" length="0.39" pos="-0.06 0.104 0.21"/>
    <shape type="capsule" radius="0.015" length="0.39" pos="-0.06 -0.104 0.21"/>
  </template>
</library>
