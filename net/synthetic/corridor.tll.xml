<?xml version="1.0" encoding="UTF-8"?>
<tlLogics>
  <tlLogic id="start" type="static" programID="0" offset="40.000">
    <phase duration="85.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="40.000" state="r"/>
  </tlLogic>
  <tlLogic id="s1" type="static" programID="0" offset="7.000">
    <phase duration="46.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="39.000" state="r"/>
  </tlLogic>
  <tlLogic id="s2" type="static" programID="0" offset="87.000">
    <phase duration="46.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="39.000" state="r"/>
  </tlLogic>
  <tlLogic id="s3" type="static" programID="0" offset="23.000">
    <phase duration="46.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="39.000" state="r"/>
  </tlLogic>
  <tlLogic id="s4" type="static" programID="0" offset="9.000">
    <phase duration="46.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="39.000" state="r"/>
  </tlLogic>
</tlLogics>
