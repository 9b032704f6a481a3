<?xml version="1.0" encoding="UTF-8"?>
<!-- RVO2's Circle example at its own parameters: agents 5 m apart on a circle (250 here:
     radius 198.9 m), radius 1.5 m, preferred speed 1 m/s (at most 2), 10 neighbours within
     15 m, 10 s horizons, steps of 0.25 s; the figures RVO2 is compared against. -->
<scenario name="circle-rvo2" dt="0.25" seconds="3000">
  <avoidance neighbor-dist="15" max-neighbors="10" time-horizon="10" time-horizon-obst="10" margin="0.1"/>
  <group count="250" speed="1" max-speed="2" radius="1.5">
    <circle center="0 0" radius="198.94"/>
    <antipode center="0 0"/>
  </group>
</scenario>
