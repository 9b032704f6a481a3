<?xml version="1.0" encoding="UTF-8"?>
<!-- A 10 m x 10 m room empties through a 1 m door in its east wall: 50 people make for the
     door, then for a square outside, where they stand. The door's line is measured; vary its
     width with `--set door.width=1.6`. -->
<scenario name="bottleneck" dt="0.0333333" seconds="240">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="50" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="4">
    <random min="-9.5 -4.5" max="-0.8 4.5"/>
    <waypoints points="0.5 0, 8 0"/>
  </group>
  <wall points="-10 -5, 0 -5"/>
  <wall points="-10 5, 0 5"/>
  <wall points="-10 -5, -10 5"/>
  <door points="0 -5, 0 5" width="1" measure="door"/>
</scenario>
