<?xml version="1.0" encoding="UTF-8"?>
<!-- Greet: the right arm rises to the side, the forearm waves three times, the arm comes down.
     z < 0 lifts the right arm outwards (towards -X); the elbow's z swings the forearm sideways. -->
<clip name="greet" skeleton="humanoid.skeleton.xml" loop="true" interpolation="slerp">
  <joint name="head" interpolation="nlerp"/>
  <key duration="0.4">
  </key>
  <key duration="0.3">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-80"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.25">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-55"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.25">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-105"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.25">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-55"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.25">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-105"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.25">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-55"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key duration="0.4">
    <rotate joint="r_shoulder" x="-15" z="-100"/> <rotate joint="r_elbow" z="-80"/>
    <rotate joint="head" y="-10" x="-5"/>
  </key>
  <key>
  </key>
</clip>
