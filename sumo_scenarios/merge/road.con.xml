<?xml version="1.0" encoding="UTF-8"?>
<!-- The ramp joins the right lane; the main road's lanes go straight on. -->
<connections>
    <connection from="main_in" to="main_out" fromLane="0" toLane="0"/>
    <connection from="main_in" to="main_out" fromLane="1" toLane="1"/>
    <connection from="ramp" to="main_out" fromLane="0" toLane="0"/>
</connections>
