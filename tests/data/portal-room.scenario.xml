<?xml version="1.0" encoding="UTF-8"?>
<!-- A room of 60 empties through a 2 m door, each aiming through it as a portal, at its
     point nearest them, then for a square beyond. -->
<scenario name="portal-room" dt="0.0333333" seconds="120">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="60" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="3">
    <random min="-9.5 -4.5" max="-0.8 4.5"/>
    <waypoints points="0.5 -1 | 0.5 1, 8 0"/>
  </group>
  <wall points="-10 -5, 0 -5"/>
  <wall points="-10 5, 0 5"/>
  <wall points="-10 -5, -10 5"/>
  <wall points="0 -5, 0 -1"/>
  <wall points="0 1, 0 5"/>
</scenario>
