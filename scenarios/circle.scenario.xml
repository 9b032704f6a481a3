<?xml version="1.0" encoding="UTF-8"?>
<!-- RVO2's Circle at human scale: 250 people 1 m apart on a circle walk to the point
     opposite, all meeting in the middle. Radius 0.3 m, 1.3 m/s (at most 2), steps of 1/30 s.
     `crowd simulate circle --agents N` grows the circle with N, keeping the spacing. -->
<scenario name="circle" dt="0.0333333" seconds="200">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="250" speed="1.3" max-speed="2" radius="0.3">
    <circle center="0 0" radius="39.79"/>
    <antipode center="0 0"/>
  </group>
</scenario>
