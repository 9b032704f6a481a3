<?xml version="1.0" encoding="UTF-8"?>
<!-- Two flows of 100 walkers cross at right angles in the middle of a square. -->
<scenario name="crossing" dt="0.0333333" seconds="360">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="100" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.3" arrive="1">
    <rectangle min="-34 -6" max="-22 6"/>
    <shift by="56 0"/>
  </group>
  <group count="100" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.3" arrive="1">
    <rectangle min="-6 -34" max="6 -22"/>
    <shift by="0 56"/>
  </group>
</scenario>
