<?xml version="1.0" encoding="UTF-8"?>
<!-- A block of 120 people at 2 per square metre walks one way down a corridor 5 m wide and
     out into the open: slowed by the density ahead while packed, spreading and speeding up
     as the front opens, and keeping to the middle (they keep right only when meeting
     someone). Each is done within 2 m of its place in the block 75 m on, where the block
     stands again at 2 per square metre. -->
<scenario name="one-way" dt="0.0333333" seconds="120">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03" model="pedestrian" keep-right="oncoming"/>
  <group count="120" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="2">
    <hexagonal min="-38 -2" max="-23 2"/>
    <shift by="75 0"/>
  </group>
  <wall points="-40 2.5, 40 2.5"/>
  <wall points="-40 -2.5, 40 -2.5"/>
  <measure name="middle" area="-2 -2.5, 2 -2.5, 2 2.5, -2 2.5"/>
  <measure name="gate" line="0 2.5, 0 -2.5"/>
</scenario>
