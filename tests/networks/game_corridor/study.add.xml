<?xml version="1.0" encoding="UTF-8"?>
<!-- Fixed-time study programs for SUMO's game corridor
     (/usr/share/sumo/tools/game/corridor/corridor.net.xml). The shipped program "0" holds each
     green for 10005 s (the interactive game switches it by hand); program "study" is a realistic
     fixed-time plan. Select it with tls_program: {gneJ10: study, gneJ11: study, gneJ12: study}
     (ecovil) or traci.trafficlight.setProgram(id, "study").

     Cycle 80 s at every junction: corridor (W-E / E-W) green 40 s, amber 3 s, all-red 2 s,
     cross street (N-S) green 30 s, amber 3 s, all-red 2 s. Phase 0 is the corridor green, so the
     corridor's green begins at t = offset (mod 80) on the simulation clock: 30 s at gneJ10 (red for
     the first 30 s: the string queues on gneE28), 45 s at gneJ11, 60 s at gneJ12 - a progression
     of 15 s per 200 m (13.3 m/s eastbound; the speed limit is 13.89 m/s).

     Link order = the shipped program's (from the net's <connection tl= linkIndex=>):
       gneJ10:  0-2 gneE12 (from N) r,s,l   3-5 gneE18 (from E) r,s,l
                6-8 gneE20 (from S) r,s,l   9-11 gneE28 (from W) r,s,l
       gneJ11:  0-2 gneE21 (from N) l,s,r   3-5 gneE25 (from E) l,s,r
                6-8 gneE14 (from S) l,s,r   9-11 gneE10 (from W) l,s,r
       gneJ12:  0-2 gneE24 (from N) r,s,l   3-5 gneE27 (from E) r,s,l
                6-8 gneE23 (from S) r,s,l   9-11 gneE11 (from W) r,s,l
     Corridor through movements: W-E gneE28->gneE10 (gneJ10 #10), gneE10->gneE11 (gneJ11 #10),
     gneE11->gneE26 (gneJ12 #10); E-W gneE27->gneE25 (gneJ12 #4), gneE25->gneE18 (gneJ11 #4),
     gneE18->gneE29 (gneJ10 #4). Left turns keep the shipped permissive 'g'. -->
<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
    <tlLogic id="gneJ10" programID="study" type="static" offset="30">
        <phase duration="40" state="rrrGGgrrrGGg" name="corridor green"/>
        <phase duration="3"  state="rrryyyrrryyy" name="corridor amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="GGgrrrGGgrrr" name="cross green"/>
        <phase duration="3"  state="yyyrrryyyrrr" name="cross amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <tlLogic id="gneJ11" programID="study" type="static" offset="45">
        <phase duration="40" state="rrrgGGrrrgGG" name="corridor green"/>
        <phase duration="3"  state="rrryyyrrryyy" name="corridor amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="gGGrrrgGGrrr" name="cross green"/>
        <phase duration="3"  state="yyyrrryyyrrr" name="cross amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
    </tlLogic>
    <tlLogic id="gneJ12" programID="study" type="static" offset="60">
        <phase duration="40" state="rrrGGgrrrGGg" name="corridor green"/>
        <phase duration="3"  state="rrryyyrrryyy" name="corridor amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
        <phase duration="30" state="GGgrrrGGgrrr" name="cross green"/>
        <phase duration="3"  state="yyyrrryyyrrr" name="cross amber"/>
        <phase duration="2"  state="rrrrrrrrrrrr" name="all red"/>
    </tlLogic>
</additional>
