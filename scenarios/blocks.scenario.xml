<?xml version="1.0" encoding="UTF-8"?>
<!-- RVO2's Blocks example: four groups of 25 in the corners cross to the opposite corner
     between four square blocks, at RVO2's parameters (radius 2 m, 1 m/s, at most 2, 5 s
     horizons, steps of 0.25 s). Each agent heads for the point opposite its start. -->
<scenario name="blocks" dt="0.25" seconds="3000">
  <avoidance neighbor-dist="15" max-neighbors="10" time-horizon="5" time-horizon-obst="5" margin="0.1"/>
  <group count="25" speed="1" max-speed="2" radius="2">
    <rectangle min="50 50" max="100 100"/>
    <antipode center="0 0"/>
  </group>
  <group count="25" speed="1" max-speed="2" radius="2">
    <rectangle min="-100 50" max="-50 100"/>
    <antipode center="0 0"/>
  </group>
  <group count="25" speed="1" max-speed="2" radius="2">
    <rectangle min="50 -100" max="100 -50"/>
    <antipode center="0 0"/>
  </group>
  <group count="25" speed="1" max-speed="2" radius="2">
    <rectangle min="-100 -100" max="-50 -50"/>
    <antipode center="0 0"/>
  </group>
  <obstacle points="-40 10, -10 10, -10 40, -40 40"/>
  <obstacle points="10 10, 40 10, 40 40, 10 40"/>
  <obstacle points="10 -40, 40 -40, 40 -10, 10 -10"/>
  <obstacle points="-40 -40, -10 -40, -10 -10, -40 -10"/>
</scenario>
