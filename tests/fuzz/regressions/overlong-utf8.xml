<world version="1">
<object name="b" shape="box" size="0.3 0.3 0.3" pos="1 0 0.15" density="2400"/>
À¯
</world>
