<?xml version="1.0" encoding="UTF-8"?>
<!-- 80 pedestrians at 2 per square metre leave a room 11 m wide by a door of 0.8 m, one body
     wide, then make for a line 12 m beyond it: those making for the door take turns (those
     arriving at the line stand, and the rest queue behind them). -->
<scenario name="narrow-door" dt="0.0333333" seconds="120">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03" model="pedestrian"/>
  <group count="80" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="1">
    <random min="-4.5 -5" max="-0.5 5"/>
    <waypoints points="0.5 0, 12 -10 | 12 10"/>
  </group>
  <wall points="-5.5 -5.5, 0 -5.5"/>
  <wall points="-5.5 5.5, 0 5.5"/>
  <wall points="-5.5 -5.5, -5.5 5.5"/>
  <wall points="0 -5.5, 0 -0.4"/>
  <wall points="0 0.4, 0 5.5"/>
</scenario>
