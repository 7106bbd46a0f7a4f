<world version="1">
<physics substeps="2000000000"/>
</world>
