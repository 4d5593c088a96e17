<?xml version="1.0" encoding="UTF-8"?>
<!-- A 2 x 2 grid of unsignalised (priority) junctions, 200 m apart; outer arms of 100 m. -->
<nodes>
    <node id="J00" x="0" y="0" type="priority"/>
    <node id="J01" x="0" y="200" type="priority"/>
    <node id="J10" x="200" y="0" type="priority"/>
    <node id="J11" x="200" y="200" type="priority"/>
    <node id="W0" x="-100" y="0" type="dead_end"/>
    <node id="W1" x="-100" y="200" type="dead_end"/>
    <node id="E0" x="300" y="0" type="dead_end"/>
    <node id="E1" x="300" y="200" type="dead_end"/>
    <node id="S0" x="0" y="-100" type="dead_end"/>
    <node id="S1" x="200" y="-100" type="dead_end"/>
    <node id="N0" x="0" y="300" type="dead_end"/>
    <node id="N1" x="200" y="300" type="dead_end"/>
</nodes>
