<?xml version="1.0" encoding="UTF-8"?>
<!-- A block of 180 at 3 per square metre walks one way down a 5 m corridor: with bodies, its
     planted feet once read 3.39 m/s at the 95th percentile, counting the frames a swing foot
     skims the ground before its heel strikes. -->
<scenario name="dense-block" dt="0.0333333" seconds="30">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="180" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="1">
    <rectangle min="-38 -2.4" max="-26 2.4"/>
    <shift by="70 0"/>
  </group>
  <wall points="-40 2.5, 45 2.5"/>
  <wall points="-40 -2.5, 45 -2.5"/>
</scenario>
