<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="e_road_start_start" from="road_start" to="start" numLanes="1" speed="17.800"/>
  <edge id="e_start_s1" from="start" to="s1" numLanes="1" speed="17.800"/>
  <edge id="e_s1_s2" from="s1" to="s2" numLanes="1" speed="17.800"/>
  <edge id="e_s2_s3" from="s2" to="s3" numLanes="1" speed="17.800"/>
  <edge id="e_s3_s4" from="s3" to="s4" numLanes="1" speed="17.800"/>
  <edge id="e_s4_stop_sign" from="s4" to="stop_sign" numLanes="1" speed="17.800"/>
  <edge id="e_stop_sign_road_end" from="stop_sign" to="road_end" numLanes="1" speed="17.800"/>
</edges>
