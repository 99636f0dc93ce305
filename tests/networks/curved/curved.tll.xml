<?xml version="1.0" encoding="UTF-8"?>
<!-- Signal programs of the curved corridor (netconvert option tllogic-files, see build.sh). The <connection>
     elements pin every signalised link to its linkIndex (the indices netconvert 1.15 assigns anyway, so the
     state strings stay valid). Main road = the W-E / E-W edges, cross = the N/S streets. Main-road through
     links: J1 1,2 (from J2_J1) and 8,9 (from W_J1); J2 4,5 (from J3_J2) and 11,12 (from J1_J2);
     J3 1,2 (from E_J3) and 8,9 (from J2_J3).
     J1: static, cycle 80 s (main 42 G + 4 y + 2 all-red, cross 26 G + 4 y + 2 all-red), offset 20:
         the main-road green begins at t = 20 s (mod 80) - red for the first 20 s (the start signal).
     J2: static, cycle 90 s (main 48 + 4 + 2, cross 30 + 4 + 2), offset 50: main green at t = 50 s (mod 90).
     J3: actuated (gap-based; SUMO places its own detectors on the incoming lanes, no induction-loop
         file needed): main green 30..55 s, cross green 18..33 s, amber 4 s, all-red 2 s: cycle 60..100 s.
     Left turns are permissive (g). -->
<tlLogics xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/tllogic_file.xsd">
    <tlLogic id="J1" type="static" programID="0" offset="20">
        <phase duration="42" state="GGGgrrrGGGgrrr" name="main green"/>
        <phase duration="4" state="yyyyrrryyyyrrr" name="main amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
        <phase duration="26" state="rrrrGGgrrrrGGg" name="cross green"/>
        <phase duration="4" state="rrrryyyrrrryyy" name="cross amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <tlLogic id="J2" type="static" programID="0" offset="50">
        <phase duration="48" state="rrrGGGgrrrGGGg" name="main green"/>
        <phase duration="4" state="rrryyyyrrryyyy" name="main amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="GGgrrrrGGgrrrr" name="cross green"/>
        <phase duration="4" state="yyyrrrryyyrrrr" name="cross amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <tlLogic id="J3" type="actuated" programID="0" offset="0">
        <param key="max-gap" value="3.0"/>
        <param key="detector-gap" value="2.0"/>
        <param key="passing-time" value="1.9"/>
        <param key="show-detectors" value="false"/>
        <phase duration="42" minDur="30" maxDur="55" state="GGGgrrrGGGgrrr" name="main green"/>
        <phase duration="4" state="yyyyrrryyyyrrr" name="main amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
        <phase duration="26" minDur="18" maxDur="33" state="rrrrGGgrrrrGGg" name="cross green"/>
        <phase duration="4" state="rrrryyyrrrryyy" name="cross amber"/>
        <phase duration="2" state="rrrrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <!-- J1 link indices -->
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0" tl="J1" linkIndex="0"/>  <!-- right -->
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0" tl="J1" linkIndex="1"/>  <!-- through -->
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1" tl="J1" linkIndex="2"/>  <!-- through -->
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0" tl="J1" linkIndex="3"/>  <!-- left -->
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0" tl="J1" linkIndex="4"/>  <!-- right -->
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0" tl="J1" linkIndex="5"/>  <!-- through -->
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1" tl="J1" linkIndex="6"/>  <!-- left -->
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0" tl="J1" linkIndex="7"/>  <!-- right -->
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0" tl="J1" linkIndex="8"/>  <!-- through -->
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1" tl="J1" linkIndex="9"/>  <!-- through -->
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0" tl="J1" linkIndex="10"/>  <!-- left -->
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0" tl="J1" linkIndex="11"/>  <!-- right -->
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0" tl="J1" linkIndex="12"/>  <!-- through -->
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1" tl="J1" linkIndex="13"/>  <!-- left -->
    <!-- J2 link indices -->
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0" tl="J2" linkIndex="0"/>  <!-- right -->
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0" tl="J2" linkIndex="1"/>  <!-- through -->
    <connection from="N2_J2" to="J2_J3" fromLane="0" toLane="1" tl="J2" linkIndex="2"/>  <!-- left -->
    <connection from="J3_J2" to="J2_N2" fromLane="0" toLane="0" tl="J2" linkIndex="3"/>  <!-- right -->
    <connection from="J3_J2" to="J2_J1" fromLane="0" toLane="0" tl="J2" linkIndex="4"/>  <!-- through -->
    <connection from="J3_J2" to="J2_J1" fromLane="1" toLane="1" tl="J2" linkIndex="5"/>  <!-- through -->
    <connection from="J3_J2" to="J2_S2" fromLane="1" toLane="0" tl="J2" linkIndex="6"/>  <!-- left -->
    <connection from="S2_J2" to="J2_J3" fromLane="0" toLane="0" tl="J2" linkIndex="7"/>  <!-- right -->
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0" tl="J2" linkIndex="8"/>  <!-- through -->
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1" tl="J2" linkIndex="9"/>  <!-- left -->
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0" tl="J2" linkIndex="10"/>  <!-- right -->
    <connection from="J1_J2" to="J2_J3" fromLane="0" toLane="0" tl="J2" linkIndex="11"/>  <!-- through -->
    <connection from="J1_J2" to="J2_J3" fromLane="1" toLane="1" tl="J2" linkIndex="12"/>  <!-- through -->
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0" tl="J2" linkIndex="13"/>  <!-- left -->
    <!-- J3 link indices -->
    <connection from="E_J3" to="J3_N3" fromLane="0" toLane="0" tl="J3" linkIndex="0"/>  <!-- right -->
    <connection from="E_J3" to="J3_J2" fromLane="0" toLane="0" tl="J3" linkIndex="1"/>  <!-- through -->
    <connection from="E_J3" to="J3_J2" fromLane="1" toLane="1" tl="J3" linkIndex="2"/>  <!-- through -->
    <connection from="E_J3" to="J3_S3" fromLane="1" toLane="0" tl="J3" linkIndex="3"/>  <!-- left -->
    <connection from="S3_J3" to="J3_E" fromLane="0" toLane="0" tl="J3" linkIndex="4"/>  <!-- right -->
    <connection from="S3_J3" to="J3_N3" fromLane="0" toLane="0" tl="J3" linkIndex="5"/>  <!-- through -->
    <connection from="S3_J3" to="J3_J2" fromLane="0" toLane="1" tl="J3" linkIndex="6"/>  <!-- left -->
    <connection from="J2_J3" to="J3_S3" fromLane="0" toLane="0" tl="J3" linkIndex="7"/>  <!-- right -->
    <connection from="J2_J3" to="J3_E" fromLane="0" toLane="0" tl="J3" linkIndex="8"/>  <!-- through -->
    <connection from="J2_J3" to="J3_E" fromLane="1" toLane="1" tl="J3" linkIndex="9"/>  <!-- through -->
    <connection from="J2_J3" to="J3_N3" fromLane="1" toLane="0" tl="J3" linkIndex="10"/>  <!-- left -->
    <connection from="N3_J3" to="J3_J2" fromLane="0" toLane="0" tl="J3" linkIndex="11"/>  <!-- right -->
    <connection from="N3_J3" to="J3_S3" fromLane="0" toLane="0" tl="J3" linkIndex="12"/>  <!-- through -->
    <connection from="N3_J3" to="J3_E" fromLane="0" toLane="1" tl="J3" linkIndex="13"/>  <!-- left -->
</tlLogics>
