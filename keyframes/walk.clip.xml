<?xml version="1.0" encoding="UTF-8"?>
<!-- Walk: the 9-key cycle of the paper. The passing pose (the swing leg lifted past the
     standing one), three keys of the right leg stepping with the left arm forward, the passing
     pose of the left leg, three mirrored keys, the right leg passing again. Two steps of 0.56 s.
     The swing foot clears the ground by at least 1.7 cm until its heel strikes (the right heel
     at 0.28 s, the left at 0.84 s).
     Angles in degrees; x < 0 swings a hanging limb forward, x > 0 bends a knee back. -->
<clip name="walk" skeleton="humanoid.skeleton.xml" loop="true" ground-speed="1.07" interpolation="slerp">
  <key duration="0.14">
    <rotate joint="r_hip" x="-12"/> <rotate joint="r_knee" x="45"/> <rotate joint="r_ankle" x="5"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.015 0"/>
    <rotate joint="r_hip" x="-30"/> <rotate joint="r_knee" x="60"/> <rotate joint="r_ankle" x="-10"/>
    <rotate joint="l_hip" x="10"/> <rotate joint="l_knee" x="2"/>
    <rotate joint="l_shoulder" x="-12"/> <rotate joint="l_elbow" x="-15"/>
    <rotate joint="r_shoulder" x="10"/> <rotate joint="r_elbow" x="-10"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.035 0"/>
    <rotate joint="r_hip" x="-24"/> <rotate joint="r_knee" x="4"/> <rotate joint="r_ankle" x="-8"/>
    <rotate joint="l_hip" x="14"/> <rotate joint="l_knee" x="12"/> <rotate joint="l_ankle" x="8"/>
    <rotate joint="l_shoulder" x="-20"/> <rotate joint="l_elbow" x="-20"/>
    <rotate joint="r_shoulder" x="16"/> <rotate joint="r_elbow" x="-12"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.015 0"/>
    <rotate joint="r_hip" x="-14"/> <rotate joint="r_knee" x="5"/>
    <rotate joint="l_hip" x="12"/> <rotate joint="l_knee" x="35"/> <rotate joint="l_ankle" x="15"/>
    <rotate joint="l_shoulder" x="-10"/> <rotate joint="l_elbow" x="-12"/>
    <rotate joint="r_shoulder" x="8"/> <rotate joint="r_elbow" x="-12"/>
  </key>
  <key duration="0.14">
    <rotate joint="l_hip" x="-12"/> <rotate joint="l_knee" x="45"/> <rotate joint="l_ankle" x="5"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.015 0"/>
    <rotate joint="l_hip" x="-30"/> <rotate joint="l_knee" x="60"/> <rotate joint="l_ankle" x="-10"/>
    <rotate joint="r_hip" x="10"/> <rotate joint="r_knee" x="2"/>
    <rotate joint="r_shoulder" x="-12"/> <rotate joint="r_elbow" x="-15"/>
    <rotate joint="l_shoulder" x="10"/> <rotate joint="l_elbow" x="-10"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.035 0"/>
    <rotate joint="l_hip" x="-24"/> <rotate joint="l_knee" x="4"/> <rotate joint="l_ankle" x="-8"/>
    <rotate joint="r_hip" x="14"/> <rotate joint="r_knee" x="12"/> <rotate joint="r_ankle" x="8"/>
    <rotate joint="r_shoulder" x="-20"/> <rotate joint="r_elbow" x="-20"/>
    <rotate joint="l_shoulder" x="16"/> <rotate joint="l_elbow" x="-12"/>
  </key>
  <key duration="0.14">
    <translate joint="pelvis" offset="0 -0.015 0"/>
    <rotate joint="l_hip" x="-14"/> <rotate joint="l_knee" x="5"/>
    <rotate joint="r_hip" x="12"/> <rotate joint="r_knee" x="35"/> <rotate joint="r_ankle" x="15"/>
    <rotate joint="r_shoulder" x="-10"/> <rotate joint="r_elbow" x="-12"/>
    <rotate joint="l_shoulder" x="8"/> <rotate joint="l_elbow" x="-12"/>
  </key>
  <key>
    <rotate joint="r_hip" x="-12"/> <rotate joint="r_knee" x="45"/> <rotate joint="r_ankle" x="5"/>
  </key>
</clip>
