<!-- A one-way block of 56 down a 5 m corridor, measured as the experiments measure: the
     density and speed in a 4 m x 5 m area, and the flow across a line through it. -->
<scenario name="measured-corridor" dt="0.0333333" seconds="40">
  <avoidance neighbor-dist="6" max-neighbors="10" time-horizon="3" time-horizon-obst="2" margin="0.03"/>
  <group count="56" speed="1.3" speed-spread="0.2" max-speed="2" radius="0.25" arrive="1">
    <rectangle min="-38 -2" max="-26 2"/>
    <shift by="70 0"/>
  </group>
  <wall points="-40 2.5, 45 2.5"/>
  <wall points="-40 -2.5, 45 -2.5"/>
  <measure name="middle" area="-2 -2.5, 2 -2.5, 2 2.5, -2 2.5"/>
  <measure name="gate" line="0 2.5, 0 -2.5"/>
</scenario>
