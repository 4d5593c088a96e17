<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="W_in"  from="W" to="C" priority="2" numLanes="2" speed="13.89"/>
    <edge id="W_out" from="C" to="W" priority="2" numLanes="2" speed="13.89"/>
    <edge id="E_in"  from="E" to="C" priority="2" numLanes="2" speed="13.89"/>
    <edge id="E_out" from="C" to="E" priority="2" numLanes="2" speed="13.89"/>
    <edge id="S_in"  from="S" to="C" priority="1" numLanes="1" speed="13.89"/>
    <edge id="S_out" from="C" to="S" priority="1" numLanes="1" speed="13.89"/>
</edges>
