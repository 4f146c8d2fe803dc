<?xml version="1.0" encoding="UTF-8"?>
<!-- Two lanes, 3.2 m wide (SUMO default); the speed limit (50 m/s) never binds: every
     vehicle's desired speed is set in its own vehicle type. -->
<edges>
    <edge id="road" from="start" to="end" numLanes="2" speed="50.0" width="3.2"/>
</edges>
