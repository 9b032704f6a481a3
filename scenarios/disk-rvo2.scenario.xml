<?xml version="1.0" encoding="UTF-8"?>
<!-- A dense disk swap at RVO2's parameters: agents on rings 5 m apart (and 5 m apart along
     each ring) all cross to the point opposite; 1000 here, `--agents` adds rings. -->
<scenario name="disk-rvo2" dt="0.25" seconds="3000">
  <avoidance neighbor-dist="15" max-neighbors="10" time-horizon="10" time-horizon-obst="10" margin="0.1"/>
  <group count="1000" speed="1" max-speed="2" radius="1.5">
    <rings center="0 0" spacing="5"/>
    <antipode center="0 0"/>
  </group>
</scenario>
