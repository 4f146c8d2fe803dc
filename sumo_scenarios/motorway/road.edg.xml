<?xml version="1.0" encoding="UTF-8"?>
<!-- Three 3.5 m lanes, 120 km/h: the flows' vehicles drive at the limit times their own
     speed factor (scenario.yaml); the ego's and the scripted vehicles' speeds are set. -->
<edges>
    <edge id="road" from="start" to="end" numLanes="3" speed="33.33" width="3.5"/>
</edges>
