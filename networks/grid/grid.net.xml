<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-12T14:32:46.365001+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="grid.nod.xml"/>
        <edge-files value="grid.edg.xml"/>
    </input>

    <output>
        <output-file value="grid.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="100.00,100.00" convBoundary="0.00,0.00,400.00,400.00" origBoundary="-100.00,-100.00,300.00,300.00" projParameter="!"/>

    <edge id=":J00_0" function="internal">
        <lane id=":J00_0_0" index="0" speed="6.51" length="9.03" shape="98.40,107.20 98.05,104.75 97.00,103.00 95.25,101.95 92.80,101.60"/>
    </edge>
    <edge id=":J00_1" function="internal">
        <lane id=":J00_1_0" index="0" speed="13.89" length="14.40" shape="98.40,107.20 98.40,92.80"/>
    </edge>
    <edge id=":J00_2" function="internal">
        <lane id=":J00_2_0" index="0" speed="8.00" length="14.19" shape="98.40,107.20 98.95,103.35 100.60,100.60 103.35,98.95 107.20,98.40"/>
    </edge>
    <edge id=":J00_3" function="internal">
        <lane id=":J00_3_0" index="0" speed="6.51" length="9.03" shape="107.20,101.60 104.75,101.95 103.00,103.00 101.95,104.75 101.60,107.20"/>
    </edge>
    <edge id=":J00_4" function="internal">
        <lane id=":J00_4_0" index="0" speed="13.89" length="14.40" shape="107.20,101.60 92.80,101.60"/>
    </edge>
    <edge id=":J00_5" function="internal">
        <lane id=":J00_5_0" index="0" speed="8.00" length="4.07" shape="107.20,101.60 103.35,101.05 103.20,100.96"/>
    </edge>
    <edge id=":J00_12" function="internal">
        <lane id=":J00_12_0" index="0" speed="8.00" length="10.13" shape="103.20,100.96 100.60,99.40 98.95,96.65 98.40,92.80"/>
    </edge>
    <edge id=":J00_6" function="internal">
        <lane id=":J00_6_0" index="0" speed="6.51" length="9.03" shape="101.60,92.80 101.95,95.25 103.00,97.00 104.75,98.05 107.20,98.40"/>
    </edge>
    <edge id=":J00_7" function="internal">
        <lane id=":J00_7_0" index="0" speed="13.89" length="14.40" shape="101.60,92.80 101.60,107.20"/>
    </edge>
    <edge id=":J00_8" function="internal">
        <lane id=":J00_8_0" index="0" speed="8.00" length="14.19" shape="101.60,92.80 101.05,96.65 99.40,99.40 96.65,101.05 92.80,101.60"/>
    </edge>
    <edge id=":J00_9" function="internal">
        <lane id=":J00_9_0" index="0" speed="6.51" length="9.03" shape="92.80,98.40 95.25,98.05 97.00,97.00 98.05,95.25 98.40,92.80"/>
    </edge>
    <edge id=":J00_10" function="internal">
        <lane id=":J00_10_0" index="0" speed="13.89" length="14.40" shape="92.80,98.40 107.20,98.40"/>
    </edge>
    <edge id=":J00_11" function="internal">
        <lane id=":J00_11_0" index="0" speed="8.00" length="4.07" shape="92.80,98.40 96.65,98.95 96.80,99.04"/>
    </edge>
    <edge id=":J00_13" function="internal">
        <lane id=":J00_13_0" index="0" speed="8.00" length="10.13" shape="96.80,99.04 99.40,100.60 101.05,103.35 101.60,107.20"/>
    </edge>
    <edge id=":J01_0" function="internal">
        <lane id=":J01_0_0" index="0" speed="6.51" length="9.03" shape="98.40,307.20 98.05,304.75 97.00,303.00 95.25,301.95 92.80,301.60"/>
    </edge>
    <edge id=":J01_1" function="internal">
        <lane id=":J01_1_0" index="0" speed="13.89" length="14.40" shape="98.40,307.20 98.40,292.80"/>
    </edge>
    <edge id=":J01_2" function="internal">
        <lane id=":J01_2_0" index="0" speed="8.00" length="14.19" shape="98.40,307.20 98.95,303.35 100.60,300.60 103.35,298.95 107.20,298.40"/>
    </edge>
    <edge id=":J01_3" function="internal">
        <lane id=":J01_3_0" index="0" speed="6.51" length="9.03" shape="107.20,301.60 104.75,301.95 103.00,303.00 101.95,304.75 101.60,307.20"/>
    </edge>
    <edge id=":J01_4" function="internal">
        <lane id=":J01_4_0" index="0" speed="13.89" length="14.40" shape="107.20,301.60 92.80,301.60"/>
    </edge>
    <edge id=":J01_5" function="internal">
        <lane id=":J01_5_0" index="0" speed="8.00" length="4.07" shape="107.20,301.60 103.35,301.05 103.20,300.96"/>
    </edge>
    <edge id=":J01_12" function="internal">
        <lane id=":J01_12_0" index="0" speed="8.00" length="10.13" shape="103.20,300.96 100.60,299.40 98.95,296.65 98.40,292.80"/>
    </edge>
    <edge id=":J01_6" function="internal">
        <lane id=":J01_6_0" index="0" speed="6.51" length="9.03" shape="101.60,292.80 101.95,295.25 103.00,297.00 104.75,298.05 107.20,298.40"/>
    </edge>
    <edge id=":J01_7" function="internal">
        <lane id=":J01_7_0" index="0" speed="13.89" length="14.40" shape="101.60,292.80 101.60,307.20"/>
    </edge>
    <edge id=":J01_8" function="internal">
        <lane id=":J01_8_0" index="0" speed="8.00" length="14.19" shape="101.60,292.80 101.05,296.65 99.40,299.40 96.65,301.05 92.80,301.60"/>
    </edge>
    <edge id=":J01_9" function="internal">
        <lane id=":J01_9_0" index="0" speed="6.51" length="9.03" shape="92.80,298.40 95.25,298.05 97.00,297.00 98.05,295.25 98.40,292.80"/>
    </edge>
    <edge id=":J01_10" function="internal">
        <lane id=":J01_10_0" index="0" speed="13.89" length="14.40" shape="92.80,298.40 107.20,298.40"/>
    </edge>
    <edge id=":J01_11" function="internal">
        <lane id=":J01_11_0" index="0" speed="8.00" length="4.07" shape="92.80,298.40 96.65,298.95 96.80,299.04"/>
    </edge>
    <edge id=":J01_13" function="internal">
        <lane id=":J01_13_0" index="0" speed="8.00" length="10.13" shape="96.80,299.04 99.40,300.60 101.05,303.35 101.60,307.20"/>
    </edge>
    <edge id=":J10_0" function="internal">
        <lane id=":J10_0_0" index="0" speed="6.51" length="9.03" shape="298.40,107.20 298.05,104.75 297.00,103.00 295.25,101.95 292.80,101.60"/>
    </edge>
    <edge id=":J10_1" function="internal">
        <lane id=":J10_1_0" index="0" speed="13.89" length="14.40" shape="298.40,107.20 298.40,92.80"/>
    </edge>
    <edge id=":J10_2" function="internal">
        <lane id=":J10_2_0" index="0" speed="8.00" length="14.19" shape="298.40,107.20 298.95,103.35 300.60,100.60 303.35,98.95 307.20,98.40"/>
    </edge>
    <edge id=":J10_3" function="internal">
        <lane id=":J10_3_0" index="0" speed="6.51" length="9.03" shape="307.20,101.60 304.75,101.95 303.00,103.00 301.95,104.75 301.60,107.20"/>
    </edge>
    <edge id=":J10_4" function="internal">
        <lane id=":J10_4_0" index="0" speed="13.89" length="14.40" shape="307.20,101.60 292.80,101.60"/>
    </edge>
    <edge id=":J10_5" function="internal">
        <lane id=":J10_5_0" index="0" speed="8.00" length="4.07" shape="307.20,101.60 303.35,101.05 303.20,100.96"/>
    </edge>
    <edge id=":J10_12" function="internal">
        <lane id=":J10_12_0" index="0" speed="8.00" length="10.13" shape="303.20,100.96 300.60,99.40 298.95,96.65 298.40,92.80"/>
    </edge>
    <edge id=":J10_6" function="internal">
        <lane id=":J10_6_0" index="0" speed="6.51" length="9.03" shape="301.60,92.80 301.95,95.25 303.00,97.00 304.75,98.05 307.20,98.40"/>
    </edge>
    <edge id=":J10_7" function="internal">
        <lane id=":J10_7_0" index="0" speed="13.89" length="14.40" shape="301.60,92.80 301.60,107.20"/>
    </edge>
    <edge id=":J10_8" function="internal">
        <lane id=":J10_8_0" index="0" speed="8.00" length="14.19" shape="301.60,92.80 301.05,96.65 299.40,99.40 296.65,101.05 292.80,101.60"/>
    </edge>
    <edge id=":J10_9" function="internal">
        <lane id=":J10_9_0" index="0" speed="6.51" length="9.03" shape="292.80,98.40 295.25,98.05 297.00,97.00 298.05,95.25 298.40,92.80"/>
    </edge>
    <edge id=":J10_10" function="internal">
        <lane id=":J10_10_0" index="0" speed="13.89" length="14.40" shape="292.80,98.40 307.20,98.40"/>
    </edge>
    <edge id=":J10_11" function="internal">
        <lane id=":J10_11_0" index="0" speed="8.00" length="4.07" shape="292.80,98.40 296.65,98.95 296.80,99.04"/>
    </edge>
    <edge id=":J10_13" function="internal">
        <lane id=":J10_13_0" index="0" speed="8.00" length="10.13" shape="296.80,99.04 299.40,100.60 301.05,103.35 301.60,107.20"/>
    </edge>
    <edge id=":J11_0" function="internal">
        <lane id=":J11_0_0" index="0" speed="6.51" length="9.03" shape="298.40,307.20 298.05,304.75 297.00,303.00 295.25,301.95 292.80,301.60"/>
    </edge>
    <edge id=":J11_1" function="internal">
        <lane id=":J11_1_0" index="0" speed="13.89" length="14.40" shape="298.40,307.20 298.40,292.80"/>
    </edge>
    <edge id=":J11_2" function="internal">
        <lane id=":J11_2_0" index="0" speed="8.00" length="14.19" shape="298.40,307.20 298.95,303.35 300.60,300.60 303.35,298.95 307.20,298.40"/>
    </edge>
    <edge id=":J11_3" function="internal">
        <lane id=":J11_3_0" index="0" speed="6.51" length="9.03" shape="307.20,301.60 304.75,301.95 303.00,303.00 301.95,304.75 301.60,307.20"/>
    </edge>
    <edge id=":J11_4" function="internal">
        <lane id=":J11_4_0" index="0" speed="13.89" length="14.40" shape="307.20,301.60 292.80,301.60"/>
    </edge>
    <edge id=":J11_5" function="internal">
        <lane id=":J11_5_0" index="0" speed="8.00" length="4.07" shape="307.20,301.60 303.35,301.05 303.20,300.96"/>
    </edge>
    <edge id=":J11_12" function="internal">
        <lane id=":J11_12_0" index="0" speed="8.00" length="10.13" shape="303.20,300.96 300.60,299.40 298.95,296.65 298.40,292.80"/>
    </edge>
    <edge id=":J11_6" function="internal">
        <lane id=":J11_6_0" index="0" speed="6.51" length="9.03" shape="301.60,292.80 301.95,295.25 303.00,297.00 304.75,298.05 307.20,298.40"/>
    </edge>
    <edge id=":J11_7" function="internal">
        <lane id=":J11_7_0" index="0" speed="13.89" length="14.40" shape="301.60,292.80 301.60,307.20"/>
    </edge>
    <edge id=":J11_8" function="internal">
        <lane id=":J11_8_0" index="0" speed="8.00" length="14.19" shape="301.60,292.80 301.05,296.65 299.40,299.40 296.65,301.05 292.80,301.60"/>
    </edge>
    <edge id=":J11_9" function="internal">
        <lane id=":J11_9_0" index="0" speed="6.51" length="9.03" shape="292.80,298.40 295.25,298.05 297.00,297.00 298.05,295.25 298.40,292.80"/>
    </edge>
    <edge id=":J11_10" function="internal">
        <lane id=":J11_10_0" index="0" speed="13.89" length="14.40" shape="292.80,298.40 307.20,298.40"/>
    </edge>
    <edge id=":J11_11" function="internal">
        <lane id=":J11_11_0" index="0" speed="8.00" length="4.07" shape="292.80,298.40 296.65,298.95 296.80,299.04"/>
    </edge>
    <edge id=":J11_13" function="internal">
        <lane id=":J11_13_0" index="0" speed="8.00" length="10.13" shape="296.80,299.04 299.40,300.60 301.05,303.35 301.60,307.20"/>
    </edge>

    <edge id="E0_J10" from="E0" to="J10" priority="2">
        <lane id="E0_J10_0" index="0" speed="13.89" length="92.80" shape="400.00,101.60 307.20,101.60"/>
    </edge>
    <edge id="E1_J11" from="E1" to="J11" priority="2">
        <lane id="E1_J11_0" index="0" speed="13.89" length="92.80" shape="400.00,301.60 307.20,301.60"/>
    </edge>
    <edge id="J00_J01" from="J00" to="J01" priority="1">
        <lane id="J00_J01_0" index="0" speed="13.89" length="185.60" shape="101.60,107.20 101.60,292.80"/>
    </edge>
    <edge id="J00_J10" from="J00" to="J10" priority="2">
        <lane id="J00_J10_0" index="0" speed="13.89" length="185.60" shape="107.20,98.40 292.80,98.40"/>
    </edge>
    <edge id="J00_S0" from="J00" to="S0" priority="1">
        <lane id="J00_S0_0" index="0" speed="13.89" length="92.80" shape="98.40,92.80 98.40,0.00"/>
    </edge>
    <edge id="J00_W0" from="J00" to="W0" priority="2">
        <lane id="J00_W0_0" index="0" speed="13.89" length="92.80" shape="92.80,101.60 0.00,101.60"/>
    </edge>
    <edge id="J01_J00" from="J01" to="J00" priority="1">
        <lane id="J01_J00_0" index="0" speed="13.89" length="185.60" shape="98.40,292.80 98.40,107.20"/>
    </edge>
    <edge id="J01_J11" from="J01" to="J11" priority="2">
        <lane id="J01_J11_0" index="0" speed="13.89" length="185.60" shape="107.20,298.40 292.80,298.40"/>
    </edge>
    <edge id="J01_N0" from="J01" to="N0" priority="1">
        <lane id="J01_N0_0" index="0" speed="13.89" length="92.80" shape="101.60,307.20 101.60,400.00"/>
    </edge>
    <edge id="J01_W1" from="J01" to="W1" priority="2">
        <lane id="J01_W1_0" index="0" speed="13.89" length="92.80" shape="92.80,301.60 0.00,301.60"/>
    </edge>
    <edge id="J10_E0" from="J10" to="E0" priority="2">
        <lane id="J10_E0_0" index="0" speed="13.89" length="92.80" shape="307.20,98.40 400.00,98.40"/>
    </edge>
    <edge id="J10_J00" from="J10" to="J00" priority="2">
        <lane id="J10_J00_0" index="0" speed="13.89" length="185.60" shape="292.80,101.60 107.20,101.60"/>
    </edge>
    <edge id="J10_J11" from="J10" to="J11" priority="1">
        <lane id="J10_J11_0" index="0" speed="13.89" length="185.60" shape="301.60,107.20 301.60,292.80"/>
    </edge>
    <edge id="J10_S1" from="J10" to="S1" priority="1">
        <lane id="J10_S1_0" index="0" speed="13.89" length="92.80" shape="298.40,92.80 298.40,0.00"/>
    </edge>
    <edge id="J11_E1" from="J11" to="E1" priority="2">
        <lane id="J11_E1_0" index="0" speed="13.89" length="92.80" shape="307.20,298.40 400.00,298.40"/>
    </edge>
    <edge id="J11_J01" from="J11" to="J01" priority="2">
        <lane id="J11_J01_0" index="0" speed="13.89" length="185.60" shape="292.80,301.60 107.20,301.60"/>
    </edge>
    <edge id="J11_J10" from="J11" to="J10" priority="1">
        <lane id="J11_J10_0" index="0" speed="13.89" length="185.60" shape="298.40,292.80 298.40,107.20"/>
    </edge>
    <edge id="J11_N1" from="J11" to="N1" priority="1">
        <lane id="J11_N1_0" index="0" speed="13.89" length="92.80" shape="301.60,307.20 301.60,400.00"/>
    </edge>
    <edge id="N0_J01" from="N0" to="J01" priority="1">
        <lane id="N0_J01_0" index="0" speed="13.89" length="92.80" shape="98.40,400.00 98.40,307.20"/>
    </edge>
    <edge id="N1_J11" from="N1" to="J11" priority="1">
        <lane id="N1_J11_0" index="0" speed="13.89" length="92.80" shape="298.40,400.00 298.40,307.20"/>
    </edge>
    <edge id="S0_J00" from="S0" to="J00" priority="1">
        <lane id="S0_J00_0" index="0" speed="13.89" length="92.80" shape="101.60,0.00 101.60,92.80"/>
    </edge>
    <edge id="S1_J10" from="S1" to="J10" priority="1">
        <lane id="S1_J10_0" index="0" speed="13.89" length="92.80" shape="301.60,0.00 301.60,92.80"/>
    </edge>
    <edge id="W0_J00" from="W0" to="J00" priority="2">
        <lane id="W0_J00_0" index="0" speed="13.89" length="92.80" shape="0.00,98.40 92.80,98.40"/>
    </edge>
    <edge id="W1_J01" from="W1" to="J01" priority="2">
        <lane id="W1_J01_0" index="0" speed="13.89" length="92.80" shape="0.00,298.40 92.80,298.40"/>
    </edge>

    <junction id="E0" type="dead_end" x="400.00" y="100.00" incLanes="J10_E0_0" intLanes="" shape="400.00,100.00 400.00,96.80 400.00,100.00"/>
    <junction id="E1" type="dead_end" x="400.00" y="300.00" incLanes="J11_E1_0" intLanes="" shape="400.00,300.00 400.00,296.80 400.00,300.00"/>
    <junction id="J00" type="priority" x="100.00" y="100.00" incLanes="J01_J00_0 J10_J00_0 S0_J00_0 W0_J00_0" intLanes=":J00_0_0 :J00_1_0 :J00_2_0 :J00_3_0 :J00_4_0 :J00_12_0 :J00_6_0 :J00_7_0 :J00_8_0 :J00_9_0 :J00_10_0 :J00_13_0" shape="96.80,107.20 103.20,107.20 103.64,104.98 104.20,104.20 104.98,103.64 105.98,103.31 107.20,103.20 107.20,96.80 104.98,96.36 104.20,95.80 103.64,95.02 103.31,94.02 103.20,92.80 96.80,92.80 96.36,95.02 95.80,95.80 95.02,96.36 94.02,96.69 92.80,96.80 92.80,103.20 95.02,103.64 95.80,104.20 96.36,104.98 96.69,105.98">
        <request index="0"  response="000000010000" foes="000100010000" cont="0"/>
        <request index="1"  response="111000110000" foes="111100110000" cont="0"/>
        <request index="2"  response="110111110000" foes="110111110000" cont="0"/>
        <request index="3"  response="000000000000" foes="100010000000" cont="0"/>
        <request index="4"  response="000000000000" foes="100110000111" cont="0"/>
        <request index="5"  response="111000000000" foes="111110000110" cont="1"/>
        <request index="6"  response="010000000000" foes="010000000100" cont="0"/>
        <request index="7"  response="110000111000" foes="110000111100" cont="0"/>
        <request index="8"  response="110000110011" foes="110000110111" cont="0"/>
        <request index="9"  response="000000000000" foes="000000100010" cont="0"/>
        <request index="10" response="000000000000" foes="000111100110" cont="0"/>
        <request index="11" response="000000011000" foes="000110111110" cont="1"/>
    </junction>
    <junction id="J01" type="priority" x="100.00" y="300.00" incLanes="N0_J01_0 J11_J01_0 J00_J01_0 W1_J01_0" intLanes=":J01_0_0 :J01_1_0 :J01_2_0 :J01_3_0 :J01_4_0 :J01_12_0 :J01_6_0 :J01_7_0 :J01_8_0 :J01_9_0 :J01_10_0 :J01_13_0" shape="96.80,307.20 103.20,307.20 103.64,304.98 104.20,304.20 104.98,303.64 105.98,303.31 107.20,303.20 107.20,296.80 104.98,296.36 104.20,295.80 103.64,295.02 103.31,294.02 103.20,292.80 96.80,292.80 96.36,295.02 95.80,295.80 95.02,296.36 94.02,296.69 92.80,296.80 92.80,303.20 95.02,303.64 95.80,304.20 96.36,304.98 96.69,305.98">
        <request index="0"  response="000000010000" foes="000100010000" cont="0"/>
        <request index="1"  response="111000110000" foes="111100110000" cont="0"/>
        <request index="2"  response="110011110000" foes="110111110000" cont="0"/>
        <request index="3"  response="000000000000" foes="100010000000" cont="0"/>
        <request index="4"  response="000000000000" foes="100110000111" cont="0"/>
        <request index="5"  response="111000000000" foes="111110000110" cont="1"/>
        <request index="6"  response="010000000000" foes="010000000100" cont="0"/>
        <request index="7"  response="110000111000" foes="110000111100" cont="0"/>
        <request index="8"  response="110000110111" foes="110000110111" cont="0"/>
        <request index="9"  response="000000000000" foes="000000100010" cont="0"/>
        <request index="10" response="000000000000" foes="000111100110" cont="0"/>
        <request index="11" response="000000011000" foes="000110111110" cont="1"/>
    </junction>
    <junction id="J10" type="priority" x="300.00" y="100.00" incLanes="J11_J10_0 E0_J10_0 S1_J10_0 J00_J10_0" intLanes=":J10_0_0 :J10_1_0 :J10_2_0 :J10_3_0 :J10_4_0 :J10_12_0 :J10_6_0 :J10_7_0 :J10_8_0 :J10_9_0 :J10_10_0 :J10_13_0" shape="296.80,107.20 303.20,107.20 303.64,104.98 304.20,104.20 304.98,103.64 305.98,103.31 307.20,103.20 307.20,96.80 304.98,96.36 304.20,95.80 303.64,95.02 303.31,94.02 303.20,92.80 296.80,92.80 296.36,95.02 295.80,95.80 295.02,96.36 294.02,96.69 292.80,96.80 292.80,103.20 295.02,103.64 295.80,104.20 296.36,104.98 296.69,105.98">
        <request index="0"  response="000000010000" foes="000100010000" cont="0"/>
        <request index="1"  response="111000110000" foes="111100110000" cont="0"/>
        <request index="2"  response="110111110000" foes="110111110000" cont="0"/>
        <request index="3"  response="000000000000" foes="100010000000" cont="0"/>
        <request index="4"  response="000000000000" foes="100110000111" cont="0"/>
        <request index="5"  response="111000000000" foes="111110000110" cont="1"/>
        <request index="6"  response="010000000000" foes="010000000100" cont="0"/>
        <request index="7"  response="110000111000" foes="110000111100" cont="0"/>
        <request index="8"  response="110000110011" foes="110000110111" cont="0"/>
        <request index="9"  response="000000000000" foes="000000100010" cont="0"/>
        <request index="10" response="000000000000" foes="000111100110" cont="0"/>
        <request index="11" response="000000011000" foes="000110111110" cont="1"/>
    </junction>
    <junction id="J11" type="priority" x="300.00" y="300.00" incLanes="N1_J11_0 E1_J11_0 J10_J11_0 J01_J11_0" intLanes=":J11_0_0 :J11_1_0 :J11_2_0 :J11_3_0 :J11_4_0 :J11_12_0 :J11_6_0 :J11_7_0 :J11_8_0 :J11_9_0 :J11_10_0 :J11_13_0" shape="296.80,307.20 303.20,307.20 303.64,304.98 304.20,304.20 304.98,303.64 305.98,303.31 307.20,303.20 307.20,296.80 304.98,296.36 304.20,295.80 303.64,295.02 303.31,294.02 303.20,292.80 296.80,292.80 296.36,295.02 295.80,295.80 295.02,296.36 294.02,296.69 292.80,296.80 292.80,303.20 295.02,303.64 295.80,304.20 296.36,304.98 296.69,305.98">
        <request index="0"  response="000000010000" foes="000100010000" cont="0"/>
        <request index="1"  response="111000110000" foes="111100110000" cont="0"/>
        <request index="2"  response="110011110000" foes="110111110000" cont="0"/>
        <request index="3"  response="000000000000" foes="100010000000" cont="0"/>
        <request index="4"  response="000000000000" foes="100110000111" cont="0"/>
        <request index="5"  response="111000000000" foes="111110000110" cont="1"/>
        <request index="6"  response="010000000000" foes="010000000100" cont="0"/>
        <request index="7"  response="110000111000" foes="110000111100" cont="0"/>
        <request index="8"  response="110000110111" foes="110000110111" cont="0"/>
        <request index="9"  response="000000000000" foes="000000100010" cont="0"/>
        <request index="10" response="000000000000" foes="000111100110" cont="0"/>
        <request index="11" response="000000011000" foes="000110111110" cont="1"/>
    </junction>
    <junction id="N0" type="dead_end" x="100.00" y="400.00" incLanes="J01_N0_0" intLanes="" shape="100.00,400.00 103.20,400.00 100.00,400.00"/>
    <junction id="N1" type="dead_end" x="300.00" y="400.00" incLanes="J11_N1_0" intLanes="" shape="300.00,400.00 303.20,400.00 300.00,400.00"/>
    <junction id="S0" type="dead_end" x="100.00" y="0.00" incLanes="J00_S0_0" intLanes="" shape="100.00,0.00 96.80,0.00 100.00,0.00"/>
    <junction id="S1" type="dead_end" x="300.00" y="0.00" incLanes="J10_S1_0" intLanes="" shape="300.00,0.00 296.80,0.00 300.00,0.00"/>
    <junction id="W0" type="dead_end" x="0.00" y="100.00" incLanes="J00_W0_0" intLanes="" shape="0.00,100.00 0.00,103.20 0.00,100.00"/>
    <junction id="W1" type="dead_end" x="0.00" y="300.00" incLanes="J01_W1_0" intLanes="" shape="0.00,300.00 0.00,303.20 0.00,300.00"/>

    <junction id=":J00_12_0" type="internal" x="103.20" y="100.96" incLanes=":J00_5_0 W0_J00_0" intLanes=":J00_1_0 :J00_2_0 :J00_7_0 :J00_8_0 :J00_9_0 :J00_10_0"/>
    <junction id=":J00_13_0" type="internal" x="96.80" y="99.04" incLanes=":J00_11_0 J10_J00_0" intLanes=":J00_1_0 :J00_2_0 :J00_3_0 :J00_4_0 :J00_7_0 :J00_8_0"/>
    <junction id=":J01_12_0" type="internal" x="103.20" y="300.96" incLanes=":J01_5_0 W1_J01_0" intLanes=":J01_1_0 :J01_2_0 :J01_7_0 :J01_8_0 :J01_9_0 :J01_10_0"/>
    <junction id=":J01_13_0" type="internal" x="96.80" y="299.04" incLanes=":J01_11_0 J11_J01_0" intLanes=":J01_1_0 :J01_2_0 :J01_3_0 :J01_4_0 :J01_7_0 :J01_8_0"/>
    <junction id=":J10_12_0" type="internal" x="303.20" y="100.96" incLanes=":J10_5_0 J00_J10_0" intLanes=":J10_1_0 :J10_2_0 :J10_7_0 :J10_8_0 :J10_9_0 :J10_10_0"/>
    <junction id=":J10_13_0" type="internal" x="296.80" y="99.04" incLanes=":J10_11_0 E0_J10_0" intLanes=":J10_1_0 :J10_2_0 :J10_3_0 :J10_4_0 :J10_7_0 :J10_8_0"/>
    <junction id=":J11_12_0" type="internal" x="303.20" y="300.96" incLanes=":J11_5_0 J01_J11_0" intLanes=":J11_1_0 :J11_2_0 :J11_7_0 :J11_8_0 :J11_9_0 :J11_10_0"/>
    <junction id=":J11_13_0" type="internal" x="296.80" y="299.04" incLanes=":J11_11_0 E1_J11_0" intLanes=":J11_1_0 :J11_2_0 :J11_3_0 :J11_4_0 :J11_7_0 :J11_8_0"/>

    <connection from="E0_J10" to="J10_J11" fromLane="0" toLane="0" via=":J10_3_0" dir="r" state="M"/>
    <connection from="E0_J10" to="J10_J00" fromLane="0" toLane="0" via=":J10_4_0" dir="s" state="M"/>
    <connection from="E0_J10" to="J10_S1" fromLane="0" toLane="0" via=":J10_5_0" dir="l" state="m"/>
    <connection from="E1_J11" to="J11_N1" fromLane="0" toLane="0" via=":J11_3_0" dir="r" state="M"/>
    <connection from="E1_J11" to="J11_J01" fromLane="0" toLane="0" via=":J11_4_0" dir="s" state="M"/>
    <connection from="E1_J11" to="J11_J10" fromLane="0" toLane="0" via=":J11_5_0" dir="l" state="m"/>
    <connection from="J00_J01" to="J01_J11" fromLane="0" toLane="0" via=":J01_6_0" dir="r" state="m"/>
    <connection from="J00_J01" to="J01_N0" fromLane="0" toLane="0" via=":J01_7_0" dir="s" state="m"/>
    <connection from="J00_J01" to="J01_W1" fromLane="0" toLane="0" via=":J01_8_0" dir="l" state="m"/>
    <connection from="J00_J10" to="J10_S1" fromLane="0" toLane="0" via=":J10_9_0" dir="r" state="M"/>
    <connection from="J00_J10" to="J10_E0" fromLane="0" toLane="0" via=":J10_10_0" dir="s" state="M"/>
    <connection from="J00_J10" to="J10_J11" fromLane="0" toLane="0" via=":J10_11_0" dir="l" state="m"/>
    <connection from="J01_J00" to="J00_W0" fromLane="0" toLane="0" via=":J00_0_0" dir="r" state="m"/>
    <connection from="J01_J00" to="J00_S0" fromLane="0" toLane="0" via=":J00_1_0" dir="s" state="m"/>
    <connection from="J01_J00" to="J00_J10" fromLane="0" toLane="0" via=":J00_2_0" dir="l" state="m"/>
    <connection from="J01_J11" to="J11_J10" fromLane="0" toLane="0" via=":J11_9_0" dir="r" state="M"/>
    <connection from="J01_J11" to="J11_E1" fromLane="0" toLane="0" via=":J11_10_0" dir="s" state="M"/>
    <connection from="J01_J11" to="J11_N1" fromLane="0" toLane="0" via=":J11_11_0" dir="l" state="m"/>
    <connection from="J10_J00" to="J00_J01" fromLane="0" toLane="0" via=":J00_3_0" dir="r" state="M"/>
    <connection from="J10_J00" to="J00_W0" fromLane="0" toLane="0" via=":J00_4_0" dir="s" state="M"/>
    <connection from="J10_J00" to="J00_S0" fromLane="0" toLane="0" via=":J00_5_0" dir="l" state="m"/>
    <connection from="J10_J11" to="J11_E1" fromLane="0" toLane="0" via=":J11_6_0" dir="r" state="m"/>
    <connection from="J10_J11" to="J11_N1" fromLane="0" toLane="0" via=":J11_7_0" dir="s" state="m"/>
    <connection from="J10_J11" to="J11_J01" fromLane="0" toLane="0" via=":J11_8_0" dir="l" state="m"/>
    <connection from="J11_J01" to="J01_N0" fromLane="0" toLane="0" via=":J01_3_0" dir="r" state="M"/>
    <connection from="J11_J01" to="J01_W1" fromLane="0" toLane="0" via=":J01_4_0" dir="s" state="M"/>
    <connection from="J11_J01" to="J01_J00" fromLane="0" toLane="0" via=":J01_5_0" dir="l" state="m"/>
    <connection from="J11_J10" to="J10_J00" fromLane="0" toLane="0" via=":J10_0_0" dir="r" state="m"/>
    <connection from="J11_J10" to="J10_S1" fromLane="0" toLane="0" via=":J10_1_0" dir="s" state="m"/>
    <connection from="J11_J10" to="J10_E0" fromLane="0" toLane="0" via=":J10_2_0" dir="l" state="m"/>
    <connection from="N0_J01" to="J01_W1" fromLane="0" toLane="0" via=":J01_0_0" dir="r" state="m"/>
    <connection from="N0_J01" to="J01_J00" fromLane="0" toLane="0" via=":J01_1_0" dir="s" state="m"/>
    <connection from="N0_J01" to="J01_J11" fromLane="0" toLane="0" via=":J01_2_0" dir="l" state="m"/>
    <connection from="N1_J11" to="J11_J01" fromLane="0" toLane="0" via=":J11_0_0" dir="r" state="m"/>
    <connection from="N1_J11" to="J11_J10" fromLane="0" toLane="0" via=":J11_1_0" dir="s" state="m"/>
    <connection from="N1_J11" to="J11_E1" fromLane="0" toLane="0" via=":J11_2_0" dir="l" state="m"/>
    <connection from="S0_J00" to="J00_J10" fromLane="0" toLane="0" via=":J00_6_0" dir="r" state="m"/>
    <connection from="S0_J00" to="J00_J01" fromLane="0" toLane="0" via=":J00_7_0" dir="s" state="m"/>
    <connection from="S0_J00" to="J00_W0" fromLane="0" toLane="0" via=":J00_8_0" dir="l" state="m"/>
    <connection from="S1_J10" to="J10_E0" fromLane="0" toLane="0" via=":J10_6_0" dir="r" state="m"/>
    <connection from="S1_J10" to="J10_J11" fromLane="0" toLane="0" via=":J10_7_0" dir="s" state="m"/>
    <connection from="S1_J10" to="J10_J00" fromLane="0" toLane="0" via=":J10_8_0" dir="l" state="m"/>
    <connection from="W0_J00" to="J00_S0" fromLane="0" toLane="0" via=":J00_9_0" dir="r" state="M"/>
    <connection from="W0_J00" to="J00_J10" fromLane="0" toLane="0" via=":J00_10_0" dir="s" state="M"/>
    <connection from="W0_J00" to="J00_J01" fromLane="0" toLane="0" via=":J00_11_0" dir="l" state="m"/>
    <connection from="W1_J01" to="J01_J00" fromLane="0" toLane="0" via=":J01_9_0" dir="r" state="M"/>
    <connection from="W1_J01" to="J01_J11" fromLane="0" toLane="0" via=":J01_10_0" dir="s" state="M"/>
    <connection from="W1_J01" to="J01_N0" fromLane="0" toLane="0" via=":J01_11_0" dir="l" state="m"/>

    <connection from=":J00_0" to="J00_W0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J00_1" to="J00_S0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J00_2" to="J00_J10" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J00_3" to="J00_J01" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J00_4" to="J00_W0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J00_5" to="J00_S0" fromLane="0" toLane="0" via=":J00_12_0" dir="l" state="m"/>
    <connection from=":J00_12" to="J00_S0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J00_6" to="J00_J10" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J00_7" to="J00_J01" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J00_8" to="J00_W0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J00_9" to="J00_S0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J00_10" to="J00_J10" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J00_11" to="J00_J01" fromLane="0" toLane="0" via=":J00_13_0" dir="l" state="m"/>
    <connection from=":J00_13" to="J00_J01" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J01_0" to="J01_W1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J01_1" to="J01_J00" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J01_2" to="J01_J11" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J01_3" to="J01_N0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J01_4" to="J01_W1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J01_5" to="J01_J00" fromLane="0" toLane="0" via=":J01_12_0" dir="l" state="m"/>
    <connection from=":J01_12" to="J01_J00" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J01_6" to="J01_J11" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J01_7" to="J01_N0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J01_8" to="J01_W1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J01_9" to="J01_J00" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J01_10" to="J01_J11" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J01_11" to="J01_N0" fromLane="0" toLane="0" via=":J01_13_0" dir="l" state="m"/>
    <connection from=":J01_13" to="J01_N0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J10_0" to="J10_J00" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J10_1" to="J10_S1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J10_2" to="J10_E0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J10_3" to="J10_J11" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J10_4" to="J10_J00" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J10_5" to="J10_S1" fromLane="0" toLane="0" via=":J10_12_0" dir="l" state="m"/>
    <connection from=":J10_12" to="J10_S1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J10_6" to="J10_E0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J10_7" to="J10_J11" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J10_8" to="J10_J00" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J10_9" to="J10_S1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J10_10" to="J10_E0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J10_11" to="J10_J11" fromLane="0" toLane="0" via=":J10_13_0" dir="l" state="m"/>
    <connection from=":J10_13" to="J10_J11" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J11_0" to="J11_J01" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J11_1" to="J11_J10" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J11_2" to="J11_E1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J11_3" to="J11_N1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J11_4" to="J11_J01" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J11_5" to="J11_J10" fromLane="0" toLane="0" via=":J11_12_0" dir="l" state="m"/>
    <connection from=":J11_12" to="J11_J10" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J11_6" to="J11_E1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J11_7" to="J11_N1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J11_8" to="J11_J01" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J11_9" to="J11_J10" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J11_10" to="J11_E1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J11_11" to="J11_N1" fromLane="0" toLane="0" via=":J11_13_0" dir="l" state="m"/>
    <connection from=":J11_13" to="J11_N1" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
