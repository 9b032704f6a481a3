<?xml version="1.0" encoding="UTF-8"?>
<!-- Idle: standing, breathing, the weight shifting onto the left foot and back and onto the
     right. The pelvis sways 1.5 cm to the side and the legs lean with it (hips and ankles turn
     about z), so that the feet stay where they stand; the free knee relaxes. 3.2 s a cycle.
     Angles in degrees; x < 0 swings a hanging limb forward, x > 0 bends a knee back. -->
<clip name="idle" skeleton="humanoid.skeleton.xml" loop="true" ground-speed="0" interpolation="slerp">
  <key duration="0.8">
    <rotate joint="l_elbow" x="-8"/> <rotate joint="r_elbow" x="-8"/>
    <rotate joint="l_shoulder" z="2"/> <rotate joint="r_shoulder" z="-2"/>
  </key>
  <key duration="0.8">
    <translate joint="pelvis" offset="0.015 0 0"/>
    <rotate joint="l_hip" z="-1"/> <rotate joint="l_ankle" z="1"/>
    <rotate joint="r_hip" x="-2" z="-1"/> <rotate joint="r_knee" x="5"/> <rotate joint="r_ankle" x="-3" z="1"/>
    <rotate joint="chest" x="-2"/> <rotate joint="head" y="5" x="-1"/>
    <rotate joint="l_elbow" x="-9"/> <rotate joint="r_elbow" x="-7"/>
    <rotate joint="l_shoulder" z="2"/> <rotate joint="r_shoulder" z="-3"/>
  </key>
  <key duration="0.8">
    <rotate joint="chest" x="1"/>
    <rotate joint="l_elbow" x="-8"/> <rotate joint="r_elbow" x="-8"/>
    <rotate joint="l_shoulder" z="2"/> <rotate joint="r_shoulder" z="-2"/>
  </key>
  <key duration="0.8">
    <translate joint="pelvis" offset="-0.015 0 0"/>
    <rotate joint="r_hip" z="1"/> <rotate joint="r_ankle" z="-1"/>
    <rotate joint="l_hip" x="-2" z="1"/> <rotate joint="l_knee" x="5"/> <rotate joint="l_ankle" x="-3" z="-1"/>
    <rotate joint="chest" x="-2"/> <rotate joint="head" y="-4" x="-1"/>
    <rotate joint="l_elbow" x="-7"/> <rotate joint="r_elbow" x="-9"/>
    <rotate joint="l_shoulder" z="3"/> <rotate joint="r_shoulder" z="-2"/>
  </key>
  <key>
    <rotate joint="l_elbow" x="-8"/> <rotate joint="r_elbow" x="-8"/>
    <rotate joint="l_shoulder" z="2"/> <rotate joint="r_shoulder" z="-2"/>
  </key>
</clip>
