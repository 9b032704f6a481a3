<?xml version="1.0" encoding="UTF-8"?>
<!-- Counter-flow in a corridor 5 m wide and 80 m long: 60 people each way, from one end to
     the open space beyond the other. -->
<scenario name="corridor" dt="0.0333333" seconds="400">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="60" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.3" arrive="1">
    <rectangle min="-38 -2" max="-26 2"/>
    <shift by="80 0"/>
  </group>
  <group count="60" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.3" arrive="1">
    <rectangle min="26 -2" max="38 2"/>
    <shift by="-80 0"/>
  </group>
  <wall points="-40 2.5, 40 2.5"/>
  <wall points="-40 -2.5, 40 -2.5"/>
</scenario>
