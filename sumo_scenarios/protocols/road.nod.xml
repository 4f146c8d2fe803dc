<?xml version="1.0" encoding="UTF-8"?>
<!-- A straight road along +x: 1200 m fits 8 s at 40 m/s behind the ego's start at 150 m,
     plus the largest gaps and the background traffic ahead. -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="end" x="1200.0" y="0.0" type="priority"/>
</nodes>
