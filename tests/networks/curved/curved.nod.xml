<?xml version="1.0" encoding="UTF-8"?>
<!-- Curved three-signal corridor for ecovil tests (build: build.sh). Main road along y = 150 sin(2 pi x / 1450);
     J1..J3 signalised 4-leg junctions, cross streets perpendicular to the main road's local tangent. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="W" x="0.00" y="0.00" type="priority"/>
    <node id="E" x="1450.00" y="-0.00" type="priority"/>
    <node id="J1" x="250.00" y="132.53" type="traffic_light" tl="J1"/>
    <node id="N1" x="203.40" y="285.59" type="priority"/>
    <node id="S1" x="296.60" y="-20.54" type="priority"/>
    <node id="J2" x="680.00" y="29.06" type="traffic_light" tl="J2"/>
    <node id="N2" x="766.03" y="163.97" type="priority"/>
    <node id="S2" x="593.97" y="-105.84" type="priority"/>
    <node id="J3" x="1100.00" y="-149.78" type="traffic_light" tl="J3"/>
    <node id="N3" x="1094.37" y="10.12" type="priority"/>
    <node id="S3" x="1105.63" y="-309.68" type="priority"/>
</nodes>
