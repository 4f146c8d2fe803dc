<?xml version="1.0" encoding="UTF-8"?>
<!-- A straight three-lane motorway, 1500 m (netconvert: see the README, "Scenarios"). -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="end" x="1500.0" y="0.0" type="priority"/>
</nodes>
