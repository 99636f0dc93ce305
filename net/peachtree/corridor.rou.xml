<?xml version="1.0" encoding="UTF-8"?>
<routes>
  <vType id="hv" carFollowModel="W99" length="4.500" minGap="1.500" cc1="0.900" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="HBEFA4/PC_petrol_Euro-4"/>
  <vType id="automated" length="4.500" minGap="2.0" accel="3.0" decel="4.5" emergencyDecel="9.0" sigma="0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="HBEFA4/PC_petrol_Euro-4"/>
  <route id="corridor" edges="e_road_start_start e_start_s1 e_s1_s2 e_s2_s3 e_s3_s4 e_s4_stop_sign e_stop_sign_road_end"/>
  <vehicle id="1" type="hv" route="corridor" depart="0" departPos="165.000" departSpeed="0" departLane="0"/>
  <vehicle id="2" type="hv" route="corridor" depart="0" departPos="157.500" departSpeed="0" departLane="0"/>
  <vehicle id="3" type="hv" route="corridor" depart="0" departPos="150.000" departSpeed="0" departLane="0"/>
  <vehicle id="4" type="hv" route="corridor" depart="0" departPos="142.500" departSpeed="0" departLane="0"/>
  <vehicle id="5" type="hv" route="corridor" depart="0" departPos="135.000" departSpeed="0" departLane="0"/>
  <vehicle id="6" type="hv" route="corridor" depart="0" departPos="127.500" departSpeed="0" departLane="0"/>
  <vehicle id="7" type="hv" route="corridor" depart="0" departPos="120.000" departSpeed="0" departLane="0"/>
  <vehicle id="8" type="hv" route="corridor" depart="0" departPos="112.500" departSpeed="0" departLane="0"/>
  <vehicle id="9" type="hv" route="corridor" depart="0" departPos="105.000" departSpeed="0" departLane="0"/>
  <vehicle id="10" type="hv" route="corridor" depart="0" departPos="97.500" departSpeed="0" departLane="0"/>
  <vehicle id="11" type="hv" route="corridor" depart="0" departPos="90.000" departSpeed="0" departLane="0"/>
  <vehicle id="12" type="hv" route="corridor" depart="0" departPos="82.500" departSpeed="0" departLane="0"/>
  <vehicle id="13" type="hv" route="corridor" depart="0" departPos="75.000" departSpeed="0" departLane="0"/>
  <vehicle id="ego" type="hv" route="corridor" depart="0" departPos="67.500" departSpeed="0" departLane="0"/>
</routes>
