<?xml version="1.0" encoding="UTF-8"?>
<!-- The humanoid's gait: standing, walking (1.07 m/s) and running (3.3 m/s). Below the walk's
     speed the walk slows down to 30% of its rate (0.32 m/s, 35 steps a minute), then blends
     into standing: a walk blended with standing swings its feet too low, and they scrape the
     ground, so that blend is kept to the slowest speeds. Above the run's
     speed the run speeds up to 130%, 4.3 m/s. Each clip plays at the ground speed its file
     gives; footfalls are found from the feet. -->
<gait name="humanoid" min-rate="0.3" max-rate="1.3">
  <clip file="idle.clip.xml"/>
  <clip file="walk.clip.xml"/>
  <clip file="run.clip.xml"/>
</gait>
