<?xml version="1.0" encoding="UTF-8"?>
<!-- A 4-arm unsignalised crossing: arms of 150 m around the centre node C. -->
<nodes>
    <node id="C" x="0" y="0" type="priority"/>
    <node id="N" x="0" y="150" type="dead_end"/>
    <node id="S" x="0" y="-150" type="dead_end"/>
    <node id="E" x="150" y="0" type="dead_end"/>
    <node id="W" x="-150" y="0" type="dead_end"/>
</nodes>
