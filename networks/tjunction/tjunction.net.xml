<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-12T14:32:46.467142+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="tjunction.nod.xml"/>
        <edge-files value="tjunction.edg.xml"/>
    </input>

    <output>
        <output-file value="tjunction.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="150.00,150.00" convBoundary="0.00,0.00,300.00,150.00" origBoundary="-150.00,-150.00,150.00,0.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="13.89" length="14.40" shape="157.20,154.80 142.80,154.80"/>
        <lane id=":C_0_1" index="1" speed="13.89" length="14.40" shape="157.20,151.60 142.80,151.60"/>
    </edge>
    <edge id=":C_2" function="internal">
        <lane id=":C_2_0" index="0" speed="8.67" length="3.71" shape="157.20,151.60 153.56,150.89"/>
    </edge>
    <edge id=":C_8" function="internal">
        <lane id=":C_8_0" index="0" speed="8.67" length="13.14" shape="153.56,150.89 153.35,150.85 150.60,148.60 148.95,144.85 148.40,139.60"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="6.51" length="9.03" shape="151.60,139.60 151.95,142.05 153.00,143.80 154.75,144.85 157.20,145.20"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="8.67" length="16.85" shape="151.60,139.60 151.05,144.85 149.40,148.60 146.65,150.85 142.80,151.60"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="6.51" length="9.03" shape="142.80,145.20 145.25,144.85 147.00,143.80 148.05,142.05 148.40,139.60"/>
    </edge>
    <edge id=":C_6" function="internal">
        <lane id=":C_6_0" index="0" speed="13.89" length="14.40" shape="142.80,145.20 157.20,145.20"/>
        <lane id=":C_6_1" index="1" speed="13.89" length="14.40" shape="142.80,148.40 157.20,148.40"/>
    </edge>

    <edge id="E_in" from="E" to="C" priority="2">
        <lane id="E_in_0" index="0" speed="13.89" length="142.80" shape="300.00,154.80 157.20,154.80"/>
        <lane id="E_in_1" index="1" speed="13.89" length="142.80" shape="300.00,151.60 157.20,151.60"/>
    </edge>
    <edge id="E_out" from="C" to="E" priority="2">
        <lane id="E_out_0" index="0" speed="13.89" length="142.80" shape="157.20,145.20 300.00,145.20"/>
        <lane id="E_out_1" index="1" speed="13.89" length="142.80" shape="157.20,148.40 300.00,148.40"/>
    </edge>
    <edge id="S_in" from="S" to="C" priority="1">
        <lane id="S_in_0" index="0" speed="13.89" length="139.60" shape="151.60,0.00 151.60,139.60"/>
    </edge>
    <edge id="S_out" from="C" to="S" priority="1">
        <lane id="S_out_0" index="0" speed="13.89" length="139.60" shape="148.40,139.60 148.40,0.00"/>
    </edge>
    <edge id="W_in" from="W" to="C" priority="2">
        <lane id="W_in_0" index="0" speed="13.89" length="142.80" shape="0.00,145.20 142.80,145.20"/>
        <lane id="W_in_1" index="1" speed="13.89" length="142.80" shape="0.00,148.40 142.80,148.40"/>
    </edge>
    <edge id="W_out" from="C" to="W" priority="2">
        <lane id="W_out_0" index="0" speed="13.89" length="142.80" shape="142.80,154.80 0.00,154.80"/>
        <lane id="W_out_1" index="1" speed="13.89" length="142.80" shape="142.80,151.60 0.00,151.60"/>
    </edge>

    <junction id="C" type="priority" x="150.00" y="150.00" incLanes="E_in_0 E_in_1 S_in_0 W_in_0 W_in_1" intLanes=":C_0_0 :C_0_1 :C_8_0 :C_3_0 :C_4_0 :C_5_0 :C_6_0 :C_6_1" shape="157.20,156.40 157.20,143.60 154.98,143.16 154.20,142.60 153.64,141.82 153.31,140.82 153.20,139.60 146.80,139.60 146.36,141.82 145.80,142.60 145.02,143.16 144.02,143.49 142.80,143.60 142.80,156.40">
        <request index="0" response="00000000" foes="00010000" cont="0"/>
        <request index="1" response="00000000" foes="00010000" cont="0"/>
        <request index="2" response="11100000" foes="11110000" cont="1"/>
        <request index="3" response="11000000" foes="11000000" cont="0"/>
        <request index="4" response="11000111" foes="11000111" cont="0"/>
        <request index="5" response="00000000" foes="00000100" cont="0"/>
        <request index="6" response="00000000" foes="00011100" cont="0"/>
        <request index="7" response="00000000" foes="00011100" cont="0"/>
    </junction>
    <junction id="E" type="dead_end" x="300.00" y="150.00" incLanes="E_out_0 E_out_1" intLanes="" shape="300.00,150.00 300.00,143.60 300.00,150.00"/>
    <junction id="S" type="dead_end" x="150.00" y="0.00" incLanes="S_out_0" intLanes="" shape="150.00,0.00 146.80,0.00 150.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="150.00" incLanes="W_out_0 W_out_1" intLanes="" shape="0.00,150.00 0.00,156.40 0.00,150.00"/>

    <junction id=":C_8_0" type="internal" x="153.56" y="150.89" incLanes=":C_2_0 W_in_0 W_in_1" intLanes=":C_4_0 :C_5_0 :C_6_0 :C_6_1"/>

    <connection from="E_in" to="W_out" fromLane="0" toLane="0" via=":C_0_0" dir="s" state="M"/>
    <connection from="E_in" to="W_out" fromLane="1" toLane="1" via=":C_0_1" dir="s" state="M"/>
    <connection from="E_in" to="S_out" fromLane="1" toLane="0" via=":C_2_0" dir="l" state="m"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" via=":C_3_0" dir="r" state="m"/>
    <connection from="S_in" to="W_out" fromLane="0" toLane="1" via=":C_4_0" dir="l" state="m"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" via=":C_5_0" dir="r" state="M"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" via=":C_6_0" dir="s" state="M"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" via=":C_6_1" dir="s" state="M"/>

    <connection from=":C_0" to="W_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_0" to="W_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_2" to="S_out" fromLane="0" toLane="0" via=":C_8_0" dir="l" state="m"/>
    <connection from=":C_8" to="S_out" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C_3" to="E_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_4" to="W_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_5" to="S_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_6" to="E_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_6" to="E_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
