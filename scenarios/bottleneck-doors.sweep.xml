<?xml version="1.0" encoding="UTF-8"?>
<!-- The bottleneck's 50 people leave through doors from 0.8 to 2.5 m wide: the flow through
     the door while people cross it, against its width (the experiments: about 1.9 per metre
     and second). `crowd sweep scenarios/bottleneck-doors.sweep.xml`, or on Ray:
     `python/crowd_ray.py sweep scenarios/bottleneck-doors.sweep.xml`. -->
<sweep scenario="bottleneck" seeds="1">
  <vary path="door.width" values="0.8, 1.0, 1.2, 1.6, 2.0, 2.5"/>
  <chart x="door.width" y="door.crossing_flow_per_metre"/>
</sweep>
