<?xml version="1.0" encoding="UTF-8"?>
<!-- Box: a guard with fists before the face, a left jab, a right cross, then a double jab.
     The chest turns into each punch (spine y < 0 brings the left shoulder forward). -->
<clip name="box" skeleton="humanoid.skeleton.xml" loop="true" interpolation="slerp">
  <key duration="0.3">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.25">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8" y="-20"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-88" z="5"/> <rotate joint="l_elbow" x="-5"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.25">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.3">
    <translate joint="pelvis" offset="0 -0.05 0"/> <rotate joint="spine" x="10" y="30"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="22"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="18"/> <rotate joint="r_ankle" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-88" z="-5"/> <rotate joint="r_elbow" x="-5"/>
  </key>
  <key duration="0.3">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.18">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8" y="-20"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-88" z="5"/> <rotate joint="l_elbow" x="-5"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.18">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key duration="0.25">
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8" y="-20"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-88" z="5"/> <rotate joint="l_elbow" x="-5"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
  <key>
    <translate joint="pelvis" offset="0 -0.04 0"/> <rotate joint="spine" x="8"/>
    <rotate joint="l_hip" x="-18"/> <rotate joint="l_knee" x="20"/> <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="15"/>
    <rotate joint="l_shoulder" x="-35" z="12"/> <rotate joint="l_elbow" x="-120"/>
    <rotate joint="r_shoulder" x="-30" z="-12"/> <rotate joint="r_elbow" x="-125"/>
  </key>
</clip>
