<?xml version="1.0"?>
<!-- A fixed wall segment: 10 cm thick, 50 cm high; objects set its length with size. -->
<library version="1">
  <template name="wall" label="wall" shape="box" size="1 0.1 0.5" density="2400" friction="0.6" fixed="true" color="0.75 0.75 0.75"/>
</library>
