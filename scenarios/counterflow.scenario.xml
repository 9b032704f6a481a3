<?xml version="1.0" encoding="UTF-8"?>
<!-- Counter-flow round a periodic corridor 30 m long and 4 m wide (what leaves at x = 15
     enters at x = -15): two blocks of 40 people at 1 per square metre, 5 m apart at both
     ends, walk into each other and through each other in lanes, as `crowd study
     counterflow` runs them at each density. Measured in a 4 m x 4 m area and across a line. -->
<scenario name="counterflow" dt="0.0333333" seconds="60">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03" model="pedestrian" keep-right="oncoming"/>
  <periodic x="-15 15"/>
  <group count="40" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25">
    <hexagonal min="-12.5 -1.75" max="-2.5 1.75"/>
    <heading direction="1 0"/>
  </group>
  <group count="40" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25">
    <hexagonal min="2.5 -1.75" max="12.5 1.75"/>
    <heading direction="-1 0"/>
  </group>
  <wall points="-20 2, 20 2"/>
  <wall points="-20 -2, 20 -2"/>
  <measure name="middle" area="-2 -2, 2 -2, 2 2, -2 2"/>
  <measure name="gate" line="0 2, 0 -2"/>
</scenario>
