<?xml version="1.0" encoding="UTF-8"?>
<!-- A plaza 60 m square with four pillars and a fountain: 1000 people, strolling to
     running (0.8 to 4 m/s), go to random places and pick new ones on arrival; a third of them
     stand a while first. The demo. -->
<scenario name="plaza" dt="0.0333333" seconds="60">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="1000" speed="2.4" speed-spread="1.6" max-speed="4.3" radius="0.3">
    <random min="-28 -28" max="28 28"/>
    <wander min="-27 -27" max="27 27" stand="0.33" pause="4"/>
  </group>
  <obstacle points="-14 -14, -10 -14, -10 -10, -14 -10"/>
  <obstacle points="10 -14, 14 -14, 14 -10, 10 -10"/>
  <obstacle points="10 10, 14 10, 14 14, 10 14"/>
  <obstacle points="-14 10, -10 10, -10 14, -14 14"/>
  <obstacle points="3 0, 2.12 2.12, 0 3, -2.12 2.12, -3 0, -2.12 -2.12, 0 -3, 2.12 -2.12"/>
  <wall points="-30 -30, 30 -30"/>
  <wall points="30 -30, 30 30"/>
  <wall points="30 30, -30 30"/>
  <wall points="-30 30, -30 -30"/>
</scenario>
