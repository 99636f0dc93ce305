<?xml version="1.0" encoding="UTF-8"?>
<routes>
  <vType id="hv" carFollowModel="W99" length="4.500" minGap="1.500" cc1="0.900" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="glosa" carFollowModel="W99" length="4.500" minGap="1.500" cc1="0.900" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G">
    <param key="has.glosa.device" value="true"/>
    <param key="device.glosa.range" value="300.000"/>
    <param key="device.glosa.max-speedfactor" value="1.1"/>
    <param key="device.glosa.min-speed" value="5.0"/>
  </vType>
  <vType id="av" length="4.500" minGap="2.0" accel="3.0" decel="4.5" emergencyDecel="9.0" sigma="0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="cav" length="4.500" minGap="2.0" accel="3.0" decel="4.5" emergencyDecel="9.0" sigma="0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="cav-q" length="4.500" minGap="2.0" accel="3.0" decel="4.5" emergencyDecel="9.0" sigma="0" speedFactor="1" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_1" carFollowModel="W99" length="4.500" minGap="1.600" cc1="0.879" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.118" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_2" carFollowModel="W99" length="4.500" minGap="1.842" cc1="0.828" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.914" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_3" carFollowModel="W99" length="4.500" minGap="1.572" cc1="0.874" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.082" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_4" carFollowModel="W99" length="4.500" minGap="1.143" cc1="0.885" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.089" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_5" carFollowModel="W99" length="4.500" minGap="1.097" cc1="1.034" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.929" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_6" carFollowModel="W99" length="4.500" minGap="1.196" cc1="0.918" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.071" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_7" carFollowModel="W99" length="4.500" minGap="1.162" cc1="0.819" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.969" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_8" carFollowModel="W99" length="4.500" minGap="1.651" cc1="0.939" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.828" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_9" carFollowModel="W99" length="4.500" minGap="1.277" cc1="0.840" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.021" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_10" carFollowModel="W99" length="4.500" minGap="1.478" cc1="0.954" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.973" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_11" carFollowModel="W99" length="4.500" minGap="1.501" cc1="0.844" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.816" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_12" carFollowModel="W99" length="4.500" minGap="1.007" cc1="0.661" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="1.017" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_13" carFollowModel="W99" length="4.500" minGap="1.633" cc1="0.787" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.996" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <vType id="hv_ego" carFollowModel="W99" length="4.500" minGap="1.073" cc1="0.973" cc2="4.000" cc3="-8.000" cc4="-0.350" cc5="0.350" cc6="11.440" cc7="0.250" cc8="3.500" cc9="1.500" accel="3.500" decel="4.5" emergencyDecel="9.0" speedFactor="0.877" speedDev="0" maxSpeed="50" emissionClass="PHEMlight5/PC_EU4_G"/>
  <route id="corridor" edges="e_road_start_start e_start_s1 e_s1_s2 e_s2_s3 e_s3_s4 e_s4_stop_sign e_stop_sign_road_end"/>
  <vehicle id="1" type="hv_1" route="corridor" depart="0" departPos="195.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="2" type="hv_2" route="corridor" depart="0" departPos="187.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="3" type="hv_3" route="corridor" depart="0" departPos="180.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="4" type="hv_4" route="corridor" depart="0" departPos="172.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="5" type="hv_5" route="corridor" depart="0" departPos="165.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="6" type="hv_6" route="corridor" depart="0" departPos="157.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="7" type="hv_7" route="corridor" depart="0" departPos="150.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="8" type="hv_8" route="corridor" depart="0" departPos="142.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="9" type="hv_9" route="corridor" depart="0" departPos="135.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="10" type="hv_10" route="corridor" depart="0" departPos="127.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="11" type="hv_11" route="corridor" depart="0" departPos="120.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="12" type="hv_12" route="corridor" depart="0" departPos="112.500" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="13" type="hv_13" route="corridor" depart="0" departPos="105.000" departSpeed="0" departLane="0" color="0,114,178"/>
  <vehicle id="ego" type="hv_ego" route="corridor" depart="0" departPos="97.500" departSpeed="0" departLane="0" color="228,26,28"/>
</routes>
