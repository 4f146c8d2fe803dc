<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="main_in" from="start" to="merge" numLanes="2" speed="33.33" width="3.2"/>
    <edge id="main_out" from="merge" to="end" numLanes="2" speed="33.33" width="3.2"/>
    <edge id="ramp" from="ramp_start" to="merge" numLanes="1" speed="22.22" width="3.2"/>
</edges>
