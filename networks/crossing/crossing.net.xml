<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-12T14:04:27.775959+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="crossing.nod.xml"/>
        <edge-files value="crossing.edg.xml"/>
    </input>

    <output>
        <output-file value="crossing.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="150.00,150.00" convBoundary="0.00,0.00,300.00,300.00" origBoundary="-150.00,-150.00,150.00,150.00" projParameter="!"/>

    <edge id=":C_0" function="internal">
        <lane id=":C_0_0" index="0" speed="6.51" length="9.03" shape="145.20,160.40 144.85,157.95 143.80,156.20 142.05,155.15 139.60,154.80"/>
    </edge>
    <edge id=":C_1" function="internal">
        <lane id=":C_1_0" index="0" speed="13.89" length="20.80" shape="145.20,160.40 145.20,139.60"/>
        <lane id=":C_1_1" index="1" speed="13.89" length="20.80" shape="148.40,160.40 148.40,139.60"/>
    </edge>
    <edge id=":C_3" function="internal">
        <lane id=":C_3_0" index="0" speed="9.26" length="19.35" shape="148.40,160.40 149.15,155.15 151.40,151.40 155.15,149.15 160.40,148.40"/>
    </edge>
    <edge id=":C_4" function="internal">
        <lane id=":C_4_0" index="0" speed="6.51" length="9.03" shape="160.40,154.80 157.95,155.15 156.20,156.20 155.15,157.95 154.80,160.40"/>
    </edge>
    <edge id=":C_5" function="internal">
        <lane id=":C_5_0" index="0" speed="13.89" length="20.80" shape="160.40,154.80 139.60,154.80"/>
        <lane id=":C_5_1" index="1" speed="13.89" length="20.80" shape="160.40,151.60 139.60,151.60"/>
    </edge>
    <edge id=":C_7" function="internal">
        <lane id=":C_7_0" index="0" speed="9.26" length="5.01" shape="160.40,151.60 155.44,150.89"/>
    </edge>
    <edge id=":C_16" function="internal">
        <lane id=":C_16_0" index="0" speed="9.26" length="14.34" shape="155.44,150.89 155.15,150.85 151.40,148.60 149.15,144.85 148.40,139.60"/>
    </edge>
    <edge id=":C_8" function="internal">
        <lane id=":C_8_0" index="0" speed="6.51" length="9.03" shape="154.80,139.60 155.15,142.05 156.20,143.80 157.95,144.85 160.40,145.20"/>
    </edge>
    <edge id=":C_9" function="internal">
        <lane id=":C_9_0" index="0" speed="13.89" length="20.80" shape="154.80,139.60 154.80,160.40"/>
        <lane id=":C_9_1" index="1" speed="13.89" length="20.80" shape="151.60,139.60 151.60,160.40"/>
    </edge>
    <edge id=":C_11" function="internal">
        <lane id=":C_11_0" index="0" speed="9.26" length="19.35" shape="151.60,139.60 150.85,144.85 148.60,148.60 144.85,150.85 139.60,151.60"/>
    </edge>
    <edge id=":C_12" function="internal">
        <lane id=":C_12_0" index="0" speed="6.51" length="9.03" shape="139.60,145.20 142.05,144.85 143.80,143.80 144.85,142.05 145.20,139.60"/>
    </edge>
    <edge id=":C_13" function="internal">
        <lane id=":C_13_0" index="0" speed="13.89" length="20.80" shape="139.60,145.20 160.40,145.20"/>
        <lane id=":C_13_1" index="1" speed="13.89" length="20.80" shape="139.60,148.40 160.40,148.40"/>
    </edge>
    <edge id=":C_15" function="internal">
        <lane id=":C_15_0" index="0" speed="9.26" length="5.01" shape="139.60,148.40 144.56,149.11"/>
    </edge>
    <edge id=":C_17" function="internal">
        <lane id=":C_17_0" index="0" speed="9.26" length="14.34" shape="144.56,149.11 144.85,149.15 148.60,151.40 150.85,155.15 151.60,160.40"/>
    </edge>

    <edge id="E_in" from="E" to="C" priority="2">
        <lane id="E_in_0" index="0" speed="13.89" length="139.60" shape="300.00,154.80 160.40,154.80"/>
        <lane id="E_in_1" index="1" speed="13.89" length="139.60" shape="300.00,151.60 160.40,151.60"/>
    </edge>
    <edge id="E_out" from="C" to="E" priority="2">
        <lane id="E_out_0" index="0" speed="13.89" length="139.60" shape="160.40,145.20 300.00,145.20"/>
        <lane id="E_out_1" index="1" speed="13.89" length="139.60" shape="160.40,148.40 300.00,148.40"/>
    </edge>
    <edge id="N_in" from="N" to="C" priority="1">
        <lane id="N_in_0" index="0" speed="13.89" length="139.60" shape="145.20,300.00 145.20,160.40"/>
        <lane id="N_in_1" index="1" speed="13.89" length="139.60" shape="148.40,300.00 148.40,160.40"/>
    </edge>
    <edge id="N_out" from="C" to="N" priority="1">
        <lane id="N_out_0" index="0" speed="13.89" length="139.60" shape="154.80,160.40 154.80,300.00"/>
        <lane id="N_out_1" index="1" speed="13.89" length="139.60" shape="151.60,160.40 151.60,300.00"/>
    </edge>
    <edge id="S_in" from="S" to="C" priority="1">
        <lane id="S_in_0" index="0" speed="13.89" length="139.60" shape="154.80,0.00 154.80,139.60"/>
        <lane id="S_in_1" index="1" speed="13.89" length="139.60" shape="151.60,0.00 151.60,139.60"/>
    </edge>
    <edge id="S_out" from="C" to="S" priority="1">
        <lane id="S_out_0" index="0" speed="13.89" length="139.60" shape="145.20,139.60 145.20,0.00"/>
        <lane id="S_out_1" index="1" speed="13.89" length="139.60" shape="148.40,139.60 148.40,0.00"/>
    </edge>
    <edge id="W_in" from="W" to="C" priority="2">
        <lane id="W_in_0" index="0" speed="13.89" length="139.60" shape="0.00,145.20 139.60,145.20"/>
        <lane id="W_in_1" index="1" speed="13.89" length="139.60" shape="0.00,148.40 139.60,148.40"/>
    </edge>
    <edge id="W_out" from="C" to="W" priority="2">
        <lane id="W_out_0" index="0" speed="13.89" length="139.60" shape="139.60,154.80 0.00,154.80"/>
        <lane id="W_out_1" index="1" speed="13.89" length="139.60" shape="139.60,151.60 0.00,151.60"/>
    </edge>

    <junction id="C" type="priority" x="150.00" y="150.00" incLanes="N_in_0 N_in_1 E_in_0 E_in_1 S_in_0 S_in_1 W_in_0 W_in_1" intLanes=":C_0_0 :C_1_0 :C_1_1 :C_3_0 :C_4_0 :C_5_0 :C_5_1 :C_16_0 :C_8_0 :C_9_0 :C_9_1 :C_11_0 :C_12_0 :C_13_0 :C_13_1 :C_17_0" shape="143.60,160.40 156.40,160.40 156.84,158.18 157.40,157.40 158.18,156.84 159.18,156.51 160.40,156.40 160.40,143.60 158.18,143.16 157.40,142.60 156.84,141.82 156.51,140.82 156.40,139.60 143.60,139.60 143.16,141.82 142.60,142.60 141.82,143.16 140.82,143.49 139.60,143.60 139.60,156.40 141.82,156.84 142.60,157.40 143.16,158.18 143.49,159.18">
        <request index="0"  response="0000000001100000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="1111000011100000" foes="1111100011100000" cont="0"/>
        <request index="2"  response="1111000011100000" foes="1111100011100000" cont="0"/>
        <request index="3"  response="1110011011100000" foes="1110011011100000" cont="0"/>
        <request index="4"  response="0000000000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000000000000000" foes="1000111000001111" cont="0"/>
        <request index="6"  response="0000000000000000" foes="1000111000001111" cont="0"/>
        <request index="7"  response="0110000000000000" foes="0110111000001110" cont="1"/>
        <request index="8"  response="0110000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="1110000011110000" foes="1110000011111000" cont="0"/>
        <request index="10" response="1110000011110000" foes="1110000011111000" cont="0"/>
        <request index="11" response="1110000011100110" foes="1110000011100110" cont="0"/>
        <request index="12" response="0000000000000000" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000000000000000" foes="0000111110001110" cont="0"/>
        <request index="14" response="0000000000000000" foes="0000111110001110" cont="0"/>
        <request index="15" response="0000000001100000" foes="0000111001101110" cont="1"/>
    </junction>
    <junction id="E" type="dead_end" x="300.00" y="150.00" incLanes="E_out_0 E_out_1" intLanes="" shape="300.00,150.00 300.00,143.60 300.00,150.00"/>
    <junction id="N" type="dead_end" x="150.00" y="300.00" incLanes="N_out_0 N_out_1" intLanes="" shape="150.00,300.00 156.40,300.00 150.00,300.00"/>
    <junction id="S" type="dead_end" x="150.00" y="0.00" incLanes="S_out_0 S_out_1" intLanes="" shape="150.00,0.00 143.60,0.00 150.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="150.00" incLanes="W_out_0 W_out_1" intLanes="" shape="0.00,150.00 0.00,156.40 0.00,150.00"/>

    <junction id=":C_16_0" type="internal" x="155.44" y="150.89" incLanes=":C_7_0 W_in_0 W_in_1" intLanes=":C_1_0 :C_1_1 :C_3_0 :C_9_0 :C_9_1 :C_11_0 :C_12_0 :C_13_0 :C_13_1"/>
    <junction id=":C_17_0" type="internal" x="144.56" y="149.11" incLanes=":C_15_0 E_in_0 E_in_1" intLanes=":C_1_0 :C_1_1 :C_3_0 :C_4_0 :C_5_0 :C_5_1 :C_9_0 :C_9_1 :C_11_0"/>

    <connection from="E_in" to="N_out" fromLane="0" toLane="0" via=":C_4_0" dir="r" state="M"/>
    <connection from="E_in" to="W_out" fromLane="0" toLane="0" via=":C_5_0" dir="s" state="M"/>
    <connection from="E_in" to="W_out" fromLane="1" toLane="1" via=":C_5_1" dir="s" state="M"/>
    <connection from="E_in" to="S_out" fromLane="1" toLane="1" via=":C_7_0" dir="l" state="m"/>
    <connection from="N_in" to="W_out" fromLane="0" toLane="0" via=":C_0_0" dir="r" state="m"/>
    <connection from="N_in" to="S_out" fromLane="0" toLane="0" via=":C_1_0" dir="s" state="m"/>
    <connection from="N_in" to="S_out" fromLane="1" toLane="1" via=":C_1_1" dir="s" state="m"/>
    <connection from="N_in" to="E_out" fromLane="1" toLane="1" via=":C_3_0" dir="l" state="m"/>
    <connection from="S_in" to="E_out" fromLane="0" toLane="0" via=":C_8_0" dir="r" state="m"/>
    <connection from="S_in" to="N_out" fromLane="0" toLane="0" via=":C_9_0" dir="s" state="m"/>
    <connection from="S_in" to="N_out" fromLane="1" toLane="1" via=":C_9_1" dir="s" state="m"/>
    <connection from="S_in" to="W_out" fromLane="1" toLane="1" via=":C_11_0" dir="l" state="m"/>
    <connection from="W_in" to="S_out" fromLane="0" toLane="0" via=":C_12_0" dir="r" state="M"/>
    <connection from="W_in" to="E_out" fromLane="0" toLane="0" via=":C_13_0" dir="s" state="M"/>
    <connection from="W_in" to="E_out" fromLane="1" toLane="1" via=":C_13_1" dir="s" state="M"/>
    <connection from="W_in" to="N_out" fromLane="1" toLane="1" via=":C_15_0" dir="l" state="m"/>

    <connection from=":C_0" to="W_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_1" to="S_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_1" to="S_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_3" to="E_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_4" to="N_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_5" to="W_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_5" to="W_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_7" to="S_out" fromLane="0" toLane="1" via=":C_16_0" dir="l" state="m"/>
    <connection from=":C_16" to="S_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_8" to="E_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_9" to="N_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_9" to="N_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_11" to="W_out" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C_12" to="S_out" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C_13" to="E_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C_13" to="E_out" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":C_15" to="N_out" fromLane="0" toLane="1" via=":C_17_0" dir="l" state="m"/>
    <connection from=":C_17" to="N_out" fromLane="0" toLane="1" dir="l" state="M"/>

</net>
