<?xml version="1.0" encoding="UTF-8"?>
<!-- Every connection at the three signalised junctions (the ones netconvert 1.15 would compute by itself),
     given explicitly so that the link indices pinned in curved.tll.xml refer to existing connections.
     Main road: lane 0 right + through, lane 1 through + left; cross streets: one lane for all movements. -->
<connections xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/connections_file.xsd">
    <!-- J1 -->
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0"/>  <!-- left -->
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1"/>  <!-- left -->
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0"/>  <!-- left -->
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1"/>  <!-- left -->
    <!-- J2 -->
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="N2_J2" to="J2_J3" fromLane="0" toLane="1"/>  <!-- left -->
    <connection from="J3_J2" to="J2_N2" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="J3_J2" to="J2_J1" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="J3_J2" to="J2_J1" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="J3_J2" to="J2_S2" fromLane="1" toLane="0"/>  <!-- left -->
    <connection from="S2_J2" to="J2_J3" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1"/>  <!-- left -->
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="J1_J2" to="J2_J3" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="J1_J2" to="J2_J3" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0"/>  <!-- left -->
    <!-- J3 -->
    <connection from="E_J3" to="J3_N3" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="E_J3" to="J3_J2" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="E_J3" to="J3_J2" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="E_J3" to="J3_S3" fromLane="1" toLane="0"/>  <!-- left -->
    <connection from="S3_J3" to="J3_E" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="S3_J3" to="J3_N3" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="S3_J3" to="J3_J2" fromLane="0" toLane="1"/>  <!-- left -->
    <connection from="J2_J3" to="J3_S3" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="J2_J3" to="J3_E" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="J2_J3" to="J3_E" fromLane="1" toLane="1"/>  <!-- through -->
    <connection from="J2_J3" to="J3_N3" fromLane="1" toLane="0"/>  <!-- left -->
    <connection from="N3_J3" to="J3_J2" fromLane="0" toLane="0"/>  <!-- right -->
    <connection from="N3_J3" to="J3_S3" fromLane="0" toLane="0"/>  <!-- through -->
    <connection from="N3_J3" to="J3_E" fromLane="0" toLane="1"/>  <!-- left -->
</connections>
