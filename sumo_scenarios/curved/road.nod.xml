<?xml version="1.0" encoding="UTF-8"?>
<!-- The paper's road bent into a gentle left arc: radius 1000 m, 1200 m of arc (69 degrees),
     the same two 3.2 m lanes (road.edg.xml). netconvert: see the README, "Scenarios". -->
<nodes>
    <node id="start" x="0.000" y="0.000" type="priority"/>
    <node id="end" x="932.039" y="637.642" type="priority"/>
</nodes>
