<?xml version="1.0" encoding="UTF-8"?>
<!-- The humanoid's gait: standing, walking (1.07 m/s) and running (3.3 m/s). Below the walk's
     speed the walk slows down to 60% of its rate, then blends into standing; above the run's
     speed the run speeds up to 130%, 4.3 m/s. Each clip plays at the ground speed its file
     gives; footfalls are found from the feet. -->
<gait name="humanoid" min-rate="0.6" max-rate="1.3">
  <clip file="idle.clip.xml"/>
  <clip file="walk.clip.xml"/>
  <clip file="run.clip.xml"/>
</gait>
