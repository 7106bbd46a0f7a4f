<world version="1">
<object name="b" shape="sphere" radius="0.1" pos="1 0 0.1" density="2400" friction="1e308"/>
</world>
