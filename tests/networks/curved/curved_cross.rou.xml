<?xml version="1.0" encoding="UTF-8"?>
<!-- The curved corridor's own traffic, 0..600 s, 520 veh/h in all: the cross streets (300 veh/h straight
     across, 60 veh/h turning onto the main road), the main road westbound (120 veh/h) and eastbound
     (40 veh/h, entering on the study route's first edge W_J1). 10 % of the vehicles are vans.
     Flows give from/to edges; SUMO routes them on insertion (shortest travel time). -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" length="4.5" minGap="2.5" accel="2.6" decel="4.5" sigma="0.5" probability="0.9"/>
    <vType id="van" vClass="delivery" length="6.5" minGap="2.5" accel="1.8" decel="4.0" sigma="0.5" maxSpeed="25" probability="0.1"/>
    <vTypeDistribution id="mix" vTypes="car van"/>

    <!-- cross streets, straight across (50 veh/h each way at each junction) -->
    <flow id="x1_ns" type="mix" from="N1_J1" to="J1_S1" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="x1_sn" type="mix" from="S1_J1" to="J1_N1" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="x2_ns" type="mix" from="N2_J2" to="J2_S2" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="x2_sn" type="mix" from="S2_J2" to="J2_N2" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="x3_ns" type="mix" from="N3_J3" to="J3_S3" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="x3_sn" type="mix" from="S3_J3" to="J3_N3" begin="0" end="600" vehsPerHour="50" departLane="best" departSpeed="max"/>

    <!-- cross streets turning onto the main road -->
    <flow id="t1_se" type="mix" from="S1_J1" to="J3_E"  begin="0" end="600" vehsPerHour="20" departLane="best" departSpeed="max"/>
    <flow id="t2_nw" type="mix" from="N2_J2" to="J1_W"  begin="0" end="600" vehsPerHour="20" departLane="best" departSpeed="max"/>
    <flow id="t2_se" type="mix" from="S2_J2" to="J3_E"  begin="0" end="600" vehsPerHour="20" departLane="best" departSpeed="max"/>

    <!-- main road -->
    <flow id="m_we" type="mix" from="W_J1" to="J3_E" begin="0" end="600" vehsPerHour="40" departLane="best" departSpeed="max"/>
    <flow id="m_ew" type="mix" from="E_J3" to="J1_W" begin="0" end="600" vehsPerHour="100" departLane="best" departSpeed="max"/>
    <flow id="m_en" type="mix" from="E_J3" to="J2_N2" begin="0" end="600" vehsPerHour="20" departLane="best" departSpeed="max"/>
</routes>
