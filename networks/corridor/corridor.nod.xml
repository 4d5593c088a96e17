<?xml version="1.0" encoding="UTF-8"?>
<!-- A corridor of two signalised crossings 200 m apart on an east-west arterial. -->
<nodes>
    <node id="J1" x="0" y="0" type="traffic_light"/>
    <node id="J2" x="200" y="0" type="traffic_light"/>
    <node id="W" x="-150" y="0" type="dead_end"/>
    <node id="E" x="350" y="0" type="dead_end"/>
    <node id="N1" x="0" y="150" type="dead_end"/>
    <node id="S1" x="0" y="-150" type="dead_end"/>
    <node id="N2" x="200" y="150" type="dead_end"/>
    <node id="S2" x="200" y="-150" type="dead_end"/>
</nodes>
