<?xml version="1.0" encoding="UTF-8"?>
<!-- Run: contact, mid-stance, flight for each leg; no standing key between steps. Two strides
     in 0.72 s, body leaning forward, elbows bent. -->
<clip name="run" skeleton="humanoid.skeleton.xml" loop="true" ground-speed="3.3" interpolation="slerp">
  <key duration="0.12">
    <translate joint="pelvis" offset="0 -0.05 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="r_hip" x="-35"/> <rotate joint="r_knee" x="15"/> <rotate joint="r_ankle" x="-10"/>
    <rotate joint="l_hip" x="20"/> <rotate joint="l_knee" x="70"/> <rotate joint="l_ankle" x="20"/>
    <rotate joint="l_shoulder" x="-35"/> <rotate joint="l_elbow" x="-80"/>
    <rotate joint="r_shoulder" x="30"/> <rotate joint="r_elbow" x="-80"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 -0.04 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="r_hip" x="-17"/> <rotate joint="r_knee" x="35"/> <rotate joint="r_ankle" x="-15"/>
    <rotate joint="l_hip" x="-40"/> <rotate joint="l_knee" x="100"/>
    <rotate joint="l_shoulder" x="-5"/> <rotate joint="l_elbow" x="-85"/>
    <rotate joint="r_shoulder" x="5"/> <rotate joint="r_elbow" x="-85"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 0.01 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="r_hip" x="25"/> <rotate joint="r_knee" x="10"/> <rotate joint="r_ankle" x="25"/>
    <rotate joint="l_hip" x="-45"/> <rotate joint="l_knee" x="35"/> <rotate joint="l_ankle" x="-5"/>
    <rotate joint="l_shoulder" x="30"/> <rotate joint="l_elbow" x="-80"/>
    <rotate joint="r_shoulder" x="-35"/> <rotate joint="r_elbow" x="-80"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 -0.05 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="l_hip" x="-35"/> <rotate joint="l_knee" x="15"/> <rotate joint="l_ankle" x="-10"/>
    <rotate joint="r_hip" x="20"/> <rotate joint="r_knee" x="70"/> <rotate joint="r_ankle" x="20"/>
    <rotate joint="r_shoulder" x="-35"/> <rotate joint="r_elbow" x="-80"/>
    <rotate joint="l_shoulder" x="30"/> <rotate joint="l_elbow" x="-80"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 -0.04 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="l_hip" x="-17"/> <rotate joint="l_knee" x="35"/> <rotate joint="l_ankle" x="-15"/>
    <rotate joint="r_hip" x="-40"/> <rotate joint="r_knee" x="100"/>
    <rotate joint="r_shoulder" x="-5"/> <rotate joint="r_elbow" x="-85"/>
    <rotate joint="l_shoulder" x="5"/> <rotate joint="l_elbow" x="-85"/>
  </key>
  <key duration="0.12">
    <translate joint="pelvis" offset="0 0.01 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="l_hip" x="25"/> <rotate joint="l_knee" x="10"/> <rotate joint="l_ankle" x="25"/>
    <rotate joint="r_hip" x="-45"/> <rotate joint="r_knee" x="35"/> <rotate joint="r_ankle" x="-5"/>
    <rotate joint="r_shoulder" x="30"/> <rotate joint="r_elbow" x="-80"/>
    <rotate joint="l_shoulder" x="-35"/> <rotate joint="l_elbow" x="-80"/>
  </key>
  <key>
    <translate joint="pelvis" offset="0 -0.05 0"/>
    <rotate joint="spine" x="10"/>
    <rotate joint="r_hip" x="-35"/> <rotate joint="r_knee" x="15"/> <rotate joint="r_ankle" x="-10"/>
    <rotate joint="l_hip" x="20"/> <rotate joint="l_knee" x="70"/> <rotate joint="l_ankle" x="20"/>
    <rotate joint="l_shoulder" x="-35"/> <rotate joint="l_elbow" x="-80"/>
    <rotate joint="r_shoulder" x="30"/> <rotate joint="r_elbow" x="-80"/>
  </key>
</clip>
