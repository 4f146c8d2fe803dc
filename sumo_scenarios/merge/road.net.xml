<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T04:35:20.257620+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="road.nod.xml"/>
        <edge-files value="road.edg.xml"/>
        <connection-files value="road.con.xml"/>
    </input>

    <output>
        <output-file value="road.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,-60.00,1500.00,0.00" origBoundary="0.00,-60.00,1500.00,0.00" projParameter="!"/>

    <edge id=":merge_0" function="internal">
        <lane id=":merge_0_0" index="0" speed="27.77" length="22.74" width="3.20" shape="367.64,-8.83 371.78,-7.74 376.88,-6.41 382.93,-5.28 389.95,-4.80"/>
    </edge>
    <edge id=":merge_1" function="internal">
        <lane id=":merge_1_0" index="0" speed="33.33" length="22.75" width="3.20" shape="367.20,-4.80 389.95,-4.80"/>
        <lane id=":merge_1_1" index="1" speed="33.33" length="22.75" width="3.20" shape="367.20,-1.60 389.95,-1.60"/>
    </edge>

    <edge id="main_in" from="start" to="merge" priority="-1">
        <lane id="main_in_0" index="0" speed="33.33" length="367.20" width="3.20" shape="0.00,-4.80 367.20,-4.80"/>
        <lane id="main_in_1" index="1" speed="33.33" length="367.20" width="3.20" shape="0.00,-1.60 367.20,-1.60"/>
    </edge>
    <edge id="main_out" from="merge" to="end" priority="-1">
        <lane id="main_out_0" index="0" speed="33.33" length="1110.05" width="3.20" shape="389.95,-4.80 1500.00,-4.80"/>
        <lane id="main_out_1" index="1" speed="33.33" length="1110.05" width="3.20" shape="389.95,-1.60 1500.00,-1.60"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge" priority="-1">
        <lane id="ramp_0" index="0" speed="22.22" length="243.08" width="3.20" shape="130.35,-61.56 367.64,-8.83"/>
    </edge>

    <junction id="end" type="dead_end" x="1500.00" y="0.00" incLanes="main_out_0 main_out_1" intLanes="" shape="1500.00,-6.40 1500.00,0.00"/>
    <junction id="merge" type="priority" x="400.00" y="0.00" incLanes="ramp_0 main_in_0 main_in_1" intLanes=":merge_0_0 :merge_1_0 :merge_1_1" shape="389.95,0.00 389.95,-6.40 385.21,-6.53 381.72,-6.90 378.87,-7.49 376.05,-8.28 372.62,-9.26 367.99,-10.39 367.30,-7.27 367.20,-6.40 367.20,0.00">
        <request index="0" response="110" foes="110" cont="0"/>
        <request index="1" response="000" foes="001" cont="0"/>
        <request index="2" response="000" foes="001" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="130.00" y="-60.00" incLanes="" intLanes="" shape="130.00,-60.00 130.69,-63.12"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-6.40"/>

    <connection from="main_in" to="main_out" fromLane="0" toLane="0" via=":merge_1_0" dir="s" state="M"/>
    <connection from="main_in" to="main_out" fromLane="1" toLane="1" via=":merge_1_1" dir="s" state="M"/>
    <connection from="ramp" to="main_out" fromLane="0" toLane="0" via=":merge_0_0" dir="s" state="m"/>

    <connection from=":merge_0" to="main_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_1" to="main_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_1" to="main_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
