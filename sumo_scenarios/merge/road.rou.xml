<?xml version="1.0" encoding="UTF-8"?>
<!-- The ego's route along the main road; the merging vehicle's own route is written per
     episode from scenario.yaml (its depart.route). -->
<routes>
    <route id="road" edges="main_in main_out"/>
</routes>
