<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-12 09:11:45 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="net/peachtree/corridor.nod.xml"/>
        <edge-files value="net/peachtree/corridor.edg.xml"/>
        <tllogic-files value="net/peachtree/corridor.tll.xml"/>
    </input>

    <output>
        <output-file value="net/peachtree/corridor.net.xml"/>
        <output.street-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
        <junctions.limit-turn-speed value="-1"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,1450.00,0.00" origBoundary="0.00,0.00,1450.00,0.00" projParameter="!"/>

    <edge id=":s1_0" function="internal">
        <lane id=":s1_0_0" index="0" speed="17.80" length="0.10" shape="460.00,-1.60 460.00,-1.60"/>
    </edge>
    <edge id=":s2_0" function="internal">
        <lane id=":s2_0_0" index="0" speed="17.80" length="0.10" shape="620.00,-1.60 620.00,-1.60"/>
    </edge>
    <edge id=":s3_0" function="internal">
        <lane id=":s3_0_0" index="0" speed="17.80" length="0.10" shape="780.00,-1.60 780.00,-1.60"/>
    </edge>
    <edge id=":s4_0" function="internal">
        <lane id=":s4_0_0" index="0" speed="17.80" length="0.10" shape="1020.00,-1.60 1020.00,-1.60"/>
    </edge>
    <edge id=":start_0" function="internal">
        <lane id=":start_0_0" index="0" speed="17.80" length="0.10" shape="170.00,-1.60 170.00,-1.60"/>
    </edge>
    <edge id=":stop_sign_0" function="internal">
        <lane id=":stop_sign_0_0" index="0" speed="17.80" length="0.10" shape="1420.00,-1.60 1420.00,-1.60"/>
    </edge>

    <edge id="e_road_start_start" from="road_start" to="start" priority="-1">
        <lane id="e_road_start_start_0" index="0" speed="17.80" length="170.00" shape="0.00,-1.60 170.00,-1.60"/>
    </edge>
    <edge id="e_s1_s2" from="s1" to="s2" priority="-1">
        <lane id="e_s1_s2_0" index="0" speed="17.80" length="160.00" shape="460.00,-1.60 620.00,-1.60"/>
    </edge>
    <edge id="e_s2_s3" from="s2" to="s3" priority="-1">
        <lane id="e_s2_s3_0" index="0" speed="17.80" length="160.00" shape="620.00,-1.60 780.00,-1.60"/>
    </edge>
    <edge id="e_s3_s4" from="s3" to="s4" priority="-1">
        <lane id="e_s3_s4_0" index="0" speed="17.80" length="240.00" shape="780.00,-1.60 1020.00,-1.60"/>
    </edge>
    <edge id="e_s4_stop_sign" from="s4" to="stop_sign" priority="-1">
        <lane id="e_s4_stop_sign_0" index="0" speed="17.80" length="400.00" shape="1020.00,-1.60 1420.00,-1.60"/>
    </edge>
    <edge id="e_start_s1" from="start" to="s1" priority="-1">
        <lane id="e_start_s1_0" index="0" speed="17.80" length="290.00" shape="170.00,-1.60 460.00,-1.60"/>
    </edge>
    <edge id="e_stop_sign_road_end" from="stop_sign" to="road_end" priority="-1">
        <lane id="e_stop_sign_road_end_0" index="0" speed="17.80" length="30.00" shape="1420.00,-1.60 1450.00,-1.60"/>
    </edge>

    <tlLogic id="s1" type="static" programID="0" offset="3">
        <phase duration="26" state="G"/>
        <phase duration="3"  state="y"/>
        <phase duration="66" state="r"/>
    </tlLogic>
    <tlLogic id="s2" type="static" programID="0" offset="1">
        <phase duration="36" state="G"/>
        <phase duration="4"  state="y"/>
        <phase duration="55" state="r"/>
    </tlLogic>
    <tlLogic id="s3" type="static" programID="0" offset="75">
        <phase duration="57" state="G"/>
        <phase duration="3"  state="y"/>
        <phase duration="35" state="r"/>
    </tlLogic>
    <tlLogic id="s4" type="static" programID="0" offset="83">
        <phase duration="28" state="G"/>
        <phase duration="3"  state="y"/>
        <phase duration="62" state="r"/>
    </tlLogic>
    <tlLogic id="start" type="static" programID="0" offset="35">
        <phase duration="81" state="G"/>
        <phase duration="5"  state="y"/>
        <phase duration="39" state="r"/>
    </tlLogic>

    <junction id="road_end" type="dead_end" x="1450.00" y="0.00" incLanes="e_stop_sign_road_end_0" intLanes="" shape="1450.00,-3.20 1450.00,0.00"/>
    <junction id="road_start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-3.20"/>
    <junction id="s1" type="traffic_light" x="460.00" y="0.00" incLanes="e_start_s1_0" intLanes=":s1_0_0" shape="460.00,0.00 460.00,-3.20 460.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="s2" type="traffic_light" x="620.00" y="0.00" incLanes="e_s1_s2_0" intLanes=":s2_0_0" shape="620.00,0.00 620.00,-3.20 620.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="s3" type="traffic_light" x="780.00" y="0.00" incLanes="e_s2_s3_0" intLanes=":s3_0_0" shape="780.00,0.00 780.00,-3.20 780.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="s4" type="traffic_light" x="1020.00" y="0.00" incLanes="e_s3_s4_0" intLanes=":s4_0_0" shape="1020.00,0.00 1020.00,-3.20 1020.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="start" type="traffic_light" x="170.00" y="0.00" incLanes="e_road_start_start_0" intLanes=":start_0_0" shape="170.00,0.00 170.00,-3.20 170.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="stop_sign" type="allway_stop" x="1420.00" y="0.00" incLanes="e_s4_stop_sign_0" intLanes=":stop_sign_0_0" shape="1420.00,0.00 1420.00,-3.20 1420.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="e_road_start_start" to="e_start_s1" fromLane="0" toLane="0" via=":start_0_0" tl="start" linkIndex="0" dir="s" state="O"/>
    <connection from="e_s1_s2" to="e_s2_s3" fromLane="0" toLane="0" via=":s2_0_0" tl="s2" linkIndex="0" dir="s" state="O"/>
    <connection from="e_s2_s3" to="e_s3_s4" fromLane="0" toLane="0" via=":s3_0_0" tl="s3" linkIndex="0" dir="s" state="O"/>
    <connection from="e_s3_s4" to="e_s4_stop_sign" fromLane="0" toLane="0" via=":s4_0_0" tl="s4" linkIndex="0" dir="s" state="O"/>
    <connection from="e_s4_stop_sign" to="e_stop_sign_road_end" fromLane="0" toLane="0" via=":stop_sign_0_0" dir="s" state="w"/>
    <connection from="e_start_s1" to="e_s1_s2" fromLane="0" toLane="0" via=":s1_0_0" tl="s1" linkIndex="0" dir="s" state="O"/>

    <connection from=":s1_0" to="e_s1_s2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":s2_0" to="e_s2_s3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":s3_0" to="e_s3_s4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":s4_0" to="e_s4_stop_sign" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":start_0" to="e_start_s1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":stop_sign_0" to="e_stop_sign_road_end" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
