<?xml version="1.0" encoding="UTF-8"?>
<!-- A T-junction: the east-west major road and a minor arm from the south; arms of 150 m. -->
<nodes>
    <node id="C" x="0" y="0" type="priority"/>
    <node id="W" x="-150" y="0" type="dead_end"/>
    <node id="E" x="150" y="0" type="dead_end"/>
    <node id="S" x="0" y="-150" type="dead_end"/>
</nodes>
