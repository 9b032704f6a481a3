<?xml version="1.0" encoding="UTF-8"?>
<!-- People walking one way round a periodic corridor 4 m wide at 2 per square metre (what
     leaves at x = 15 enters at x = -15), measured as the corridor experiments measure: the
     density and speed in a 4 m x 4 m area, the flow across a line. Weidmann's fundamental
     diagram gives 0.61 m/s and 1.21 per metre and second at this density. -->
<scenario name="periodic" dt="0.0333333" seconds="60">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03" model="pedestrian" keep-right="oncoming"/>
  <periodic x="-15 15"/>
  <group count="240" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25">
    <hexagonal min="-15 -1.75" max="15 1.75"/>
    <heading direction="1 0"/>
  </group>
  <wall points="-20 2, 20 2"/>
  <wall points="-20 -2, 20 -2"/>
  <measure name="middle" area="-2 -2, 2 -2, 2 2, -2 2"/>
  <measure name="gate" line="0 2, 0 -2"/>
</scenario>
