<?xml version="1.0" encoding="UTF-8"?>
<tlLogics>
  <tlLogic id="start" type="static" programID="0" offset="35.000">
    <phase duration="81.000" state="G"/>
    <phase duration="5.000" state="y"/>
    <phase duration="39.000" state="r"/>
  </tlLogic>
  <tlLogic id="s1" type="static" programID="0" offset="3.000">
    <phase duration="26.000" state="G"/>
    <phase duration="3.000" state="y"/>
    <phase duration="66.000" state="r"/>
  </tlLogic>
  <tlLogic id="s2" type="static" programID="0" offset="1.000">
    <phase duration="36.000" state="G"/>
    <phase duration="4.000" state="y"/>
    <phase duration="55.000" state="r"/>
  </tlLogic>
  <tlLogic id="s3" type="static" programID="0" offset="75.000">
    <phase duration="57.000" state="G"/>
    <phase duration="3.000" state="y"/>
    <phase duration="35.000" state="r"/>
  </tlLogic>
  <tlLogic id="s4" type="static" programID="0" offset="83.000">
    <phase duration="28.000" state="G"/>
    <phase duration="3.000" state="y"/>
    <phase duration="62.000" state="r"/>
  </tlLogic>
</tlLogics>
