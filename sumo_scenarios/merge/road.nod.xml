<?xml version="1.0" encoding="UTF-8"?>
<!-- A motorway merge: the two-lane main road (main_in, main_out) and a one-lane on-ramp
     joining its right lane at x = 400 m (netconvert: see the README, "Scenarios"). -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="merge" x="400.0" y="0.0" type="priority"/>
    <node id="end" x="1500.0" y="0.0" type="priority"/>
    <node id="ramp_start" x="130.0" y="-60.0" type="priority"/>
</nodes>
