<?xml version="1.0" encoding="UTF-8"?>
<!-- East-west streets have priority over north-south ones. -->
<edges>
    <edge id="J00_J10" from="J00" to="J10" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J10_J00" from="J10" to="J00" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J00_J01" from="J00" to="J01" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J01_J00" from="J01" to="J00" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J01_J11" from="J01" to="J11" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J11_J01" from="J11" to="J01" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J10_J11" from="J10" to="J11" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J11_J10" from="J11" to="J10" priority="1" numLanes="1" speed="13.89"/>
    <edge id="W0_J00" from="W0" to="J00" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J00_W0" from="J00" to="W0" priority="2" numLanes="1" speed="13.89"/>
    <edge id="W1_J01" from="W1" to="J01" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J01_W1" from="J01" to="W1" priority="2" numLanes="1" speed="13.89"/>
    <edge id="E0_J10" from="E0" to="J10" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J10_E0" from="J10" to="E0" priority="2" numLanes="1" speed="13.89"/>
    <edge id="E1_J11" from="E1" to="J11" priority="2" numLanes="1" speed="13.89"/>
    <edge id="J11_E1" from="J11" to="E1" priority="2" numLanes="1" speed="13.89"/>
    <edge id="S0_J00" from="S0" to="J00" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J00_S0" from="J00" to="S0" priority="1" numLanes="1" speed="13.89"/>
    <edge id="S1_J10" from="S1" to="J10" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J10_S1" from="J10" to="S1" priority="1" numLanes="1" speed="13.89"/>
    <edge id="N0_J01" from="N0" to="J01" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J01_N0" from="J01" to="N0" priority="1" numLanes="1" speed="13.89"/>
    <edge id="N1_J11" from="N1" to="J11" priority="1" numLanes="1" speed="13.89"/>
    <edge id="J11_N1" from="J11" to="N1" priority="1" numLanes="1" speed="13.89"/>
</edges>
