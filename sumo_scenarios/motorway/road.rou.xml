<?xml version="1.0" encoding="UTF-8"?>
<!-- The one route. Vehicles and their types are written per episode by warnsim from
     scenario.yaml (exact positions, insertionChecks="none"). -->
<routes>
    <route id="road" edges="road"/>
</routes>
