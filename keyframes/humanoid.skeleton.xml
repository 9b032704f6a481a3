<?xml version="1.0" encoding="UTF-8"?>
<!-- An adult humanoid, 1.77 m tall, in metres with Y up, facing +Z; its left is +X.
     Offsets place a joint relative to its parent; each <bone> is the box drawn for the joint,
     in the joint's own space (centre and full edge lengths). -->
<skeleton name="humanoid" units="m" up="y">
  <joint name="pelvis" offset="0 0.95 0">
    <bone center="0 0 0" size="0.30 0.14 0.18"/>
  </joint>
  <joint name="spine" parent="pelvis" offset="0 0.08 0">
    <bone center="0 0.12 0" size="0.27 0.22 0.16"/>
  </joint>
  <joint name="chest" parent="spine" offset="0 0.24 0">
    <bone center="0 0.13 0" size="0.36 0.26 0.20"/>
  </joint>
  <joint name="neck" parent="chest" offset="0 0.25 0">
    <bone center="0 0.04 0" size="0.08 0.08 0.08"/>
  </joint>
  <joint name="head" parent="neck" offset="0 0.07 0">
    <bone center="0 0.085 0.01" size="0.17 0.19 0.20"/>
  </joint>

  <joint name="l_shoulder" parent="chest" offset="0.20 0.21 0">
    <bone center="0 -0.14 0" size="0.09 0.28 0.09"/>
  </joint>
  <joint name="l_elbow" parent="l_shoulder" offset="0 -0.28 0">
    <bone center="0 -0.13 0" size="0.08 0.26 0.08"/>
  </joint>
  <joint name="l_wrist" parent="l_elbow" offset="0 -0.26 0">
    <bone center="0 -0.08 0" size="0.07 0.16 0.04"/>
  </joint>
  <joint name="r_shoulder" parent="chest" offset="-0.20 0.21 0">
    <bone center="0 -0.14 0" size="0.09 0.28 0.09"/>
  </joint>
  <joint name="r_elbow" parent="r_shoulder" offset="0 -0.28 0">
    <bone center="0 -0.13 0" size="0.08 0.26 0.08"/>
  </joint>
  <joint name="r_wrist" parent="r_elbow" offset="0 -0.26 0">
    <bone center="0 -0.08 0" size="0.07 0.16 0.04"/>
  </joint>

  <joint name="l_hip" parent="pelvis" offset="0.10 -0.05 0">
    <bone center="0 -0.21 0" size="0.13 0.42 0.13"/>
  </joint>
  <joint name="l_knee" parent="l_hip" offset="0 -0.42 0">
    <bone center="0 -0.21 0" size="0.10 0.42 0.10"/>
  </joint>
  <joint name="l_ankle" parent="l_knee" offset="0 -0.42 0">
    <bone center="0 -0.03 0.05" size="0.09 0.06 0.24"/>
  </joint>
  <joint name="r_hip" parent="pelvis" offset="-0.10 -0.05 0">
    <bone center="0 -0.21 0" size="0.13 0.42 0.13"/>
  </joint>
  <joint name="r_knee" parent="r_hip" offset="0 -0.42 0">
    <bone center="0 -0.21 0" size="0.10 0.42 0.10"/>
  </joint>
  <joint name="r_ankle" parent="r_knee" offset="0 -0.42 0">
    <bone center="0 -0.03 0.05" size="0.09 0.06 0.24"/>
  </joint>
</skeleton>
