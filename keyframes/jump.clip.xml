<?xml version="1.0" encoding="UTF-8"?>
<!-- Jump: stand, crouch with the arms back, take off with the arms up, a ballistic flight
     (pelvis heights follow a parabola over 0.55 s), land, absorb, stand. -->
<clip name="jump" skeleton="humanoid.skeleton.xml" loop="true" interpolation="slerp">
  <key duration="0.4">
  </key>
  <key duration="0.3">
    <translate joint="pelvis" offset="0 -0.31 0"/> <rotate joint="spine" x="30"/> <rotate joint="neck" x="-20"/>
    <rotate joint="l_hip" x="-60"/> <rotate joint="l_knee" x="100"/> <rotate joint="l_ankle" x="-40"/>
    <rotate joint="r_hip" x="-60"/> <rotate joint="r_knee" x="100"/> <rotate joint="r_ankle" x="-40"/>
    <rotate joint="l_shoulder" x="50"/> <rotate joint="r_shoulder" x="50"/>
    <rotate joint="l_elbow" x="-10"/> <rotate joint="r_elbow" x="-10"/>
  </key>
  <key duration="0.1375">
    <translate joint="pelvis" offset="0 0.05 0"/>
    <rotate joint="l_ankle" x="30"/> <rotate joint="r_ankle" x="30"/>
    <rotate joint="l_shoulder" x="-160"/> <rotate joint="r_shoulder" x="-160"/>
  </key>
  <key duration="0.1375">
    <translate joint="pelvis" offset="0 0.33 0"/>
    <rotate joint="l_hip" x="-20"/> <rotate joint="l_knee" x="40"/> <rotate joint="l_ankle" x="15"/>
    <rotate joint="r_hip" x="-20"/> <rotate joint="r_knee" x="40"/> <rotate joint="r_ankle" x="15"/>
    <rotate joint="l_shoulder" x="-155"/> <rotate joint="r_shoulder" x="-155"/>
  </key>
  <key duration="0.1375">
    <translate joint="pelvis" offset="0 0.42 0"/>
    <rotate joint="l_hip" x="-35"/> <rotate joint="l_knee" x="70"/> <rotate joint="l_ankle" x="5"/>
    <rotate joint="r_hip" x="-35"/> <rotate joint="r_knee" x="70"/> <rotate joint="r_ankle" x="5"/>
    <rotate joint="l_shoulder" x="-140"/> <rotate joint="r_shoulder" x="-140"/>
  </key>
  <key duration="0.1375">
    <translate joint="pelvis" offset="0 0.33 0"/>
    <rotate joint="l_hip" x="-20"/> <rotate joint="l_knee" x="35"/> <rotate joint="l_ankle" x="0"/>
    <rotate joint="r_hip" x="-20"/> <rotate joint="r_knee" x="35"/> <rotate joint="r_ankle" x="0"/>
    <rotate joint="l_shoulder" x="-110"/> <rotate joint="r_shoulder" x="-110"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 0.0 0"/>
    <rotate joint="l_hip" x="-10"/> <rotate joint="l_knee" x="15"/> <rotate joint="l_ankle" x="-5"/>
    <rotate joint="r_hip" x="-10"/> <rotate joint="r_knee" x="15"/> <rotate joint="r_ankle" x="-5"/>
    <rotate joint="l_shoulder" x="-70"/> <rotate joint="r_shoulder" x="-70"/>
  </key>
  <key duration="0.4">
    <translate joint="pelvis" offset="0 -0.2 0"/> <rotate joint="spine" x="20"/>
    <rotate joint="l_hip" x="-45"/> <rotate joint="l_knee" x="80"/> <rotate joint="l_ankle" x="-35"/>
    <rotate joint="r_hip" x="-45"/> <rotate joint="r_knee" x="80"/> <rotate joint="r_ankle" x="-35"/>
    <rotate joint="l_shoulder" x="-30"/> <rotate joint="r_shoulder" x="-30"/>
    <rotate joint="l_elbow" x="-20"/> <rotate joint="r_elbow" x="-20"/>
  </key>
  <key>
  </key>
</clip>
