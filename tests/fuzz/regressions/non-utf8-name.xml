<world version="1">
<object name="bÿþ" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15" density="2400"/>
</world>
