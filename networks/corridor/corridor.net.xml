<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-12T14:32:46.152139+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="corridor.nod.xml"/>
        <edge-files value="corridor.edg.xml"/>
    </input>

    <output>
        <output-file value="corridor.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="150.00,150.00" convBoundary="0.00,0.00,500.00,300.00" origBoundary="-150.00,-150.00,350.00,150.00" projParameter="!"/>

    <edge id=":J1_0" function="internal">
        <lane id=":J1_0_0" index="0" speed="6.51" length="9.03" shape="148.40,160.40 148.05,157.95 147.00,156.20 145.25,155.15 142.80,154.80"/>
    </edge>
    <edge id=":J1_1" function="internal">
        <lane id=":J1_1_0" index="0" speed="13.89" length="20.80" shape="148.40,160.40 148.40,139.60"/>
    </edge>
    <edge id=":J1_2" function="internal">
        <lane id=":J1_2_0" index="0" speed="8.67" length="5.56" shape="148.40,160.40 148.95,155.15 149.06,154.89"/>
    </edge>
    <edge id=":J1_14" function="internal">
        <lane id=":J1_14_0" index="0" speed="8.67" length="11.29" shape="149.06,154.89 150.60,151.40 153.35,149.15 157.20,148.40"/>
    </edge>
    <edge id=":J1_3" function="internal">
        <lane id=":J1_3_0" index="0" speed="6.51" length="9.03" shape="157.20,154.80 154.75,155.15 153.00,156.20 151.95,157.95 151.60,160.40"/>
    </edge>
    <edge id=":J1_4" function="internal">
        <lane id=":J1_4_0" index="0" speed="13.89" length="14.40" shape="157.20,154.80 142.80,154.80"/>
        <lane id=":J1_4_1" index="1" speed="13.89" length="14.40" shape="157.20,151.60 142.80,151.60"/>
    </edge>
    <edge id=":J1_6" function="internal">
        <lane id=":J1_6_0" index="0" speed="8.67" length="3.71" shape="157.20,151.60 153.56,150.89"/>
    </edge>
    <edge id=":J1_15" function="internal">
        <lane id=":J1_15_0" index="0" speed="8.67" length="13.14" shape="153.56,150.89 153.35,150.85 150.60,148.60 148.95,144.85 148.40,139.60"/>
    </edge>
    <edge id=":J1_7" function="internal">
        <lane id=":J1_7_0" index="0" speed="6.51" length="9.03" shape="151.60,139.60 151.95,142.05 153.00,143.80 154.75,144.85 157.20,145.20"/>
    </edge>
    <edge id=":J1_8" function="internal">
        <lane id=":J1_8_0" index="0" speed="13.89" length="20.80" shape="151.60,139.60 151.60,160.40"/>
    </edge>
    <edge id=":J1_9" function="internal">
        <lane id=":J1_9_0" index="0" speed="8.67" length="5.56" shape="151.60,139.60 151.05,144.85 150.94,145.11"/>
    </edge>
    <edge id=":J1_16" function="internal">
        <lane id=":J1_16_0" index="0" speed="8.67" length="11.29" shape="150.94,145.11 149.40,148.60 146.65,150.85 142.80,151.60"/>
    </edge>
    <edge id=":J1_10" function="internal">
        <lane id=":J1_10_0" index="0" speed="6.51" length="9.03" shape="142.80,145.20 145.25,144.85 147.00,143.80 148.05,142.05 148.40,139.60"/>
    </edge>
    <edge id=":J1_11" function="internal">
        <lane id=":J1_11_0" index="0" speed="13.89" length="14.40" shape="142.80,145.20 157.20,145.20"/>
        <lane id=":J1_11_1" index="1" speed="13.89" length="14.40" shape="142.80,148.40 157.20,148.40"/>
    </edge>
    <edge id=":J1_13" function="internal">
        <lane id=":J1_13_0" index="0" speed="8.67" length="3.71" shape="142.80,148.40 146.44,149.11"/>
    </edge>
    <edge id=":J1_17" function="internal">
        <lane id=":J1_17_0" index="0" speed="8.67" length="13.14" shape="146.44,149.11 146.65,149.15 149.40,151.40 151.05,155.15 151.60,160.40"/>
    </edge>
    <edge id=":J2_0" function="internal">
        <lane id=":J2_0_0" index="0" speed="6.51" length="9.03" shape="348.40,160.40 348.05,157.95 347.00,156.20 345.25,155.15 342.80,154.80"/>
    </edge>
    <edge id=":J2_1" function="internal">
        <lane id=":J2_1_0" index="0" speed="13.89" length="20.80" shape="348.40,160.40 348.40,139.60"/>
    </edge>
    <edge id=":J2_2" function="internal">
        <lane id=":J2_2_0" index="0" speed="8.67" length="5.56" shape="348.40,160.40 348.95,155.15 349.06,154.89"/>
    </edge>
    <edge id=":J2_14" function="internal">
        <lane id=":J2_14_0" index="0" speed="8.67" length="11.29" shape="349.06,154.89 350.60,151.40 353.35,149.15 357.20,148.40"/>
    </edge>
    <edge id=":J2_3" function="internal">
        <lane id=":J2_3_0" index="0" speed="6.51" length="9.03" shape="357.20,154.80 354.75,155.15 353.00,156.20 351.95,157.95 351.60,160.40"/>
    </edge>
    <edge id=":J2_4" function="internal">
        <lane id=":J2_4_0" index="0" speed="13.89" length="14.40" shape="357.20,154.80 342.80,154.80"/>
        <lane id=":J2_4_1" index="1" speed="13.89" length="14.40" shape="357.20,151.60 342.80,151.60"/>
    </edge>
    <edge id=":J2_6" function="internal">
        <lane id=":J2_6_0" index="0" speed="8.67" length="3.71" shape="357.20,151.60 353.56,150.89"/>
    </edge>
    <edge id=":J2_15" function="internal">
        <lane id=":J2_15_0" index="0" speed="8.67" length="13.14" shape="353.56,150.89 353.35,150.85 350.60,148.60 348.95,144.85 348.40,139.60"/>
    </edge>
    <edge id=":J2_7" function="internal">
        <lane id=":J2_7_0" index="0" speed="6.51" length="9.03" shape="351.60,139.60 351.95,142.05 353.00,143.80 354.75,144.85 357.20,145.20"/>
    </edge>
    <edge id=":J2_8" function="internal">
        <lane id=":J2_8_0" index="0" speed="13.89" length="20.80" shape="351.60,139.60 351.60,160.40"/>
    </edge>
    <edge id=":J2_9" function="internal">
        <lane id=":J2_9_0" index="0" speed="8.67" length="5.56" shape="351.60,139.60 351.05,144.85 350.94,145.11"/>
    </edge>
    <edge id=":J2_16" function="internal">
        <lane id=":J2_16_0" index="0" speed="8.67" length="11.29" shape="350.94,145.11 349.40,148.60 346.65,150.85 342.80,151.60"/>
    </edge>
    <edge id=":J2_10" function="internal">
        <lane id=":J2_10_0" index="0" speed="6.51" length="9.03" shape="342.80,145.20 345.25,144.85 347.00,143.80 348.05,142.05 348.40,139.60"/>
    </edge>
    <edge id=":J2_11" function="internal">
        <lane id=":J2_11_0" index="0" speed="13.89" length="14.40" shape="342.80,145.20 357.20,145.20"/>
        <lane id=":J2_11_1" index="1" speed="13.89" length="14.40" shape="342.80,148.40 357.20,148.40"/>
    </edge>
    <edge id=":J2_13" function="internal">
        <lane id=":J2_13_0" index="0" speed="8.67" length="3.71" shape="342.80,148.40 346.44,149.11"/>
    </edge>
    <edge id=":J2_17" function="internal">
        <lane id=":J2_17_0" index="0" speed="8.67" length="13.14" shape="346.44,149.11 346.65,149.15 349.40,151.40 351.05,155.15 351.60,160.40"/>
    </edge>

    <edge id="E_J2" from="E" to="J2" priority="2">
        <lane id="E_J2_0" index="0" speed="13.89" length="142.80" shape="500.00,154.80 357.20,154.80"/>
        <lane id="E_J2_1" index="1" speed="13.89" length="142.80" shape="500.00,151.60 357.20,151.60"/>
    </edge>
    <edge id="J1_J2" from="J1" to="J2" priority="2">
        <lane id="J1_J2_0" index="0" speed="13.89" length="185.60" shape="157.20,145.20 342.80,145.20"/>
        <lane id="J1_J2_1" index="1" speed="13.89" length="185.60" shape="157.20,148.40 342.80,148.40"/>
    </edge>
    <edge id="J1_N1" from="J1" to="N1" priority="1">
        <lane id="J1_N1_0" index="0" speed="13.89" length="139.60" shape="151.60,160.40 151.60,300.00"/>
    </edge>
    <edge id="J1_S1" from="J1" to="S1" priority="1">
        <lane id="J1_S1_0" index="0" speed="13.89" length="139.60" shape="148.40,139.60 148.40,0.00"/>
    </edge>
    <edge id="J1_W" from="J1" to="W" priority="2">
        <lane id="J1_W_0" index="0" speed="13.89" length="142.80" shape="142.80,154.80 0.00,154.80"/>
        <lane id="J1_W_1" index="1" speed="13.89" length="142.80" shape="142.80,151.60 0.00,151.60"/>
    </edge>
    <edge id="J2_E" from="J2" to="E" priority="2">
        <lane id="J2_E_0" index="0" speed="13.89" length="142.80" shape="357.20,145.20 500.00,145.20"/>
        <lane id="J2_E_1" index="1" speed="13.89" length="142.80" shape="357.20,148.40 500.00,148.40"/>
    </edge>
    <edge id="J2_J1" from="J2" to="J1" priority="2">
        <lane id="J2_J1_0" index="0" speed="13.89" length="185.60" shape="342.80,154.80 157.20,154.80"/>
        <lane id="J2_J1_1" index="1" speed="13.89" length="185.60" shape="342.80,151.60 157.20,151.60"/>
    </edge>
    <edge id="J2_N2" from="J2" to="N2" priority="1">
        <lane id="J2_N2_0" index="0" speed="13.89" length="139.60" shape="351.60,160.40 351.60,300.00"/>
    </edge>
    <edge id="J2_S2" from="J2" to="S2" priority="1">
        <lane id="J2_S2_0" index="0" speed="13.89" length="139.60" shape="348.40,139.60 348.40,0.00"/>
    </edge>
    <edge id="N1_J1" from="N1" to="J1" priority="1">
        <lane id="N1_J1_0" index="0" speed="13.89" length="139.60" shape="148.40,300.00 148.40,160.40"/>
    </edge>
    <edge id="N2_J2" from="N2" to="J2" priority="1">
        <lane id="N2_J2_0" index="0" speed="13.89" length="139.60" shape="348.40,300.00 348.40,160.40"/>
    </edge>
    <edge id="S1_J1" from="S1" to="J1" priority="1">
        <lane id="S1_J1_0" index="0" speed="13.89" length="139.60" shape="151.60,0.00 151.60,139.60"/>
    </edge>
    <edge id="S2_J2" from="S2" to="J2" priority="1">
        <lane id="S2_J2_0" index="0" speed="13.89" length="139.60" shape="351.60,0.00 351.60,139.60"/>
    </edge>
    <edge id="W_J1" from="W" to="J1" priority="2">
        <lane id="W_J1_0" index="0" speed="13.89" length="142.80" shape="0.00,145.20 142.80,145.20"/>
        <lane id="W_J1_1" index="1" speed="13.89" length="142.80" shape="0.00,148.40 142.80,148.40"/>
    </edge>

    <tlLogic id="J1" type="static" programID="0" offset="0">
        <phase duration="42" state="rrrGGGgrrrGGGg"/>
        <phase duration="3"  state="rrryyyyrrryyyy"/>
        <phase duration="42" state="GGgrrrrGGgrrrr"/>
        <phase duration="3"  state="yyyrrrryyyrrrr"/>
    </tlLogic>
    <tlLogic id="J2" type="static" programID="0" offset="0">
        <phase duration="42" state="rrrGGGgrrrGGGg"/>
        <phase duration="3"  state="rrryyyyrrryyyy"/>
        <phase duration="42" state="GGgrrrrGGgrrrr"/>
        <phase duration="3"  state="yyyrrrryyyrrrr"/>
    </tlLogic>

    <junction id="E" type="dead_end" x="500.00" y="150.00" incLanes="J2_E_0 J2_E_1" intLanes="" shape="500.00,150.00 500.00,143.60 500.00,150.00"/>
    <junction id="J1" type="traffic_light" x="150.00" y="150.00" incLanes="N1_J1_0 J2_J1_0 J2_J1_1 S1_J1_0 W_J1_0 W_J1_1" intLanes=":J1_0_0 :J1_1_0 :J1_14_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_15_0 :J1_7_0 :J1_8_0 :J1_16_0 :J1_10_0 :J1_11_0 :J1_11_1 :J1_17_0" shape="146.80,160.40 153.20,160.40 153.64,158.18 154.20,157.40 154.98,156.84 155.98,156.51 157.20,156.40 157.20,143.60 154.98,143.16 154.20,142.60 153.64,141.82 153.31,140.82 153.20,139.60 146.80,139.60 146.36,141.82 145.80,142.60 145.02,143.16 144.02,143.49 142.80,143.60 142.80,156.40 145.02,156.84 145.80,157.40 146.36,158.18 146.69,159.18">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="1"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00000000000100" foes="10001100000111" cont="0"/>
        <request index="5"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="6"  response="01111000000100" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="1"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00001000000000" foes="00001111000110" cont="0"/>
        <request index="12" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="13" response="00001000111100" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="J2" type="traffic_light" x="350.00" y="150.00" incLanes="N2_J2_0 E_J2_0 E_J2_1 S2_J2_0 J1_J2_0 J1_J2_1" intLanes=":J2_0_0 :J2_1_0 :J2_14_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_15_0 :J2_7_0 :J2_8_0 :J2_16_0 :J2_10_0 :J2_11_0 :J2_11_1 :J2_17_0" shape="346.80,160.40 353.20,160.40 353.64,158.18 354.20,157.40 354.98,156.84 355.98,156.51 357.20,156.40 357.20,143.60 354.98,143.16 354.20,142.60 353.64,141.82 353.31,140.82 353.20,139.60 346.80,139.60 346.36,141.82 345.80,142.60 345.02,143.16 344.02,143.49 342.80,143.60 342.80,156.40 345.02,156.84 345.80,157.40 346.36,158.18 346.69,159.18">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="1"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00000000000100" foes="10001100000111" cont="0"/>
        <request index="5"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="6"  response="01111000000100" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="1"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00001000000000" foes="00001111000110" cont="0"/>
        <request index="12" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="13" response="00001000111100" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="N1" type="dead_end" x="150.00" y="300.00" incLanes="J1_N1_0" intLanes="" shape="150.00,300.00 153.20,300.00 150.00,300.00"/>
    <junction id="N2" type="dead_end" x="350.00" y="300.00" incLanes="J2_N2_0" intLanes="" shape="350.00,300.00 353.20,300.00 350.00,300.00"/>
    <junction id="S1" type="dead_end" x="150.00" y="0.00" incLanes="J1_S1_0" intLanes="" shape="150.00,0.00 146.80,0.00 150.00,0.00"/>
    <junction id="S2" type="dead_end" x="350.00" y="0.00" incLanes="J2_S2_0" intLanes="" shape="350.00,0.00 346.80,0.00 350.00,0.00"/>
    <junction id="W" type="dead_end" x="0.00" y="150.00" incLanes="J1_W_0 J1_W_1" intLanes="" shape="0.00,150.00 0.00,156.40 0.00,150.00"/>

    <junction id=":J1_14_0" type="internal" x="149.06" y="154.89" incLanes=":J1_2_0 S1_J1_0" intLanes=":J1_4_0 :J1_4_1 :J1_6_0 :J1_7_0 :J1_8_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_15_0" type="internal" x="153.56" y="150.89" incLanes=":J1_6_0 W_J1_0 W_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_8_0 :J1_9_0 :J1_10_0 :J1_11_0 :J1_11_1"/>
    <junction id=":J1_16_0" type="internal" x="150.94" y="145.11" incLanes=":J1_9_0 N1_J1_0" intLanes=":J1_0_0 :J1_1_0 :J1_4_0 :J1_4_1 :J1_6_0 :J1_11_0 :J1_11_1 :J1_13_0"/>
    <junction id=":J1_17_0" type="internal" x="146.44" y="149.11" incLanes=":J1_13_0 J2_J1_0 J2_J1_1" intLanes=":J1_1_0 :J1_2_0 :J1_3_0 :J1_4_0 :J1_4_1 :J1_8_0 :J1_9_0"/>
    <junction id=":J2_14_0" type="internal" x="349.06" y="154.89" incLanes=":J2_2_0 S2_J2_0" intLanes=":J2_4_0 :J2_4_1 :J2_6_0 :J2_7_0 :J2_8_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_15_0" type="internal" x="353.56" y="150.89" incLanes=":J2_6_0 J1_J2_0 J1_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_8_0 :J2_9_0 :J2_10_0 :J2_11_0 :J2_11_1"/>
    <junction id=":J2_16_0" type="internal" x="350.94" y="145.11" incLanes=":J2_9_0 N2_J2_0" intLanes=":J2_0_0 :J2_1_0 :J2_4_0 :J2_4_1 :J2_6_0 :J2_11_0 :J2_11_1 :J2_13_0"/>
    <junction id=":J2_17_0" type="internal" x="346.44" y="149.11" incLanes=":J2_13_0 E_J2_0 E_J2_1" intLanes=":J2_1_0 :J2_2_0 :J2_3_0 :J2_4_0 :J2_4_1 :J2_8_0 :J2_9_0"/>

    <connection from="E_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_3_0" tl="J2" linkIndex="3" dir="r" state="O"/>
    <connection from="E_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_4_0" tl="J2" linkIndex="4" dir="s" state="O"/>
    <connection from="E_J2" to="J2_J1" fromLane="1" toLane="1" via=":J2_4_1" tl="J2" linkIndex="5" dir="s" state="O"/>
    <connection from="E_J2" to="J2_S2" fromLane="1" toLane="0" via=":J2_6_0" tl="J2" linkIndex="6" dir="l" state="o"/>
    <connection from="J1_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_10_0" tl="J2" linkIndex="10" dir="r" state="O"/>
    <connection from="J1_J2" to="J2_E" fromLane="0" toLane="0" via=":J2_11_0" tl="J2" linkIndex="11" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_E" fromLane="1" toLane="1" via=":J2_11_1" tl="J2" linkIndex="12" dir="s" state="O"/>
    <connection from="J1_J2" to="J2_N2" fromLane="1" toLane="0" via=":J2_13_0" tl="J2" linkIndex="13" dir="l" state="o"/>
    <connection from="J2_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_3_0" tl="J1" linkIndex="3" dir="r" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_4_0" tl="J1" linkIndex="4" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_W" fromLane="1" toLane="1" via=":J1_4_1" tl="J1" linkIndex="5" dir="s" state="O"/>
    <connection from="J2_J1" to="J1_S1" fromLane="1" toLane="0" via=":J1_6_0" tl="J1" linkIndex="6" dir="l" state="o"/>
    <connection from="N1_J1" to="J1_W" fromLane="0" toLane="0" via=":J1_0_0" tl="J1" linkIndex="0" dir="r" state="o"/>
    <connection from="N1_J1" to="J1_S1" fromLane="0" toLane="0" via=":J1_1_0" tl="J1" linkIndex="1" dir="s" state="o"/>
    <connection from="N1_J1" to="J1_J2" fromLane="0" toLane="1" via=":J1_2_0" tl="J1" linkIndex="2" dir="l" state="o"/>
    <connection from="N2_J2" to="J2_J1" fromLane="0" toLane="0" via=":J2_0_0" tl="J2" linkIndex="0" dir="r" state="o"/>
    <connection from="N2_J2" to="J2_S2" fromLane="0" toLane="0" via=":J2_1_0" tl="J2" linkIndex="1" dir="s" state="o"/>
    <connection from="N2_J2" to="J2_E" fromLane="0" toLane="1" via=":J2_2_0" tl="J2" linkIndex="2" dir="l" state="o"/>
    <connection from="S1_J1" to="J1_J2" fromLane="0" toLane="0" via=":J1_7_0" tl="J1" linkIndex="7" dir="r" state="o"/>
    <connection from="S1_J1" to="J1_N1" fromLane="0" toLane="0" via=":J1_8_0" tl="J1" linkIndex="8" dir="s" state="o"/>
    <connection from="S1_J1" to="J1_W" fromLane="0" toLane="1" via=":J1_9_0" tl="J1" linkIndex="9" dir="l" state="o"/>
    <connection from="S2_J2" to="J2_E" fromLane="0" toLane="0" via=":J2_7_0" tl="J2" linkIndex="7" dir="r" state="o"/>
    <connection from="S2_J2" to="J2_N2" fromLane="0" toLane="0" via=":J2_8_0" tl="J2" linkIndex="8" dir="s" state="o"/>
    <connection from="S2_J2" to="J2_J1" fromLane="0" toLane="1" via=":J2_9_0" tl="J2" linkIndex="9" dir="l" state="o"/>
    <connection from="W_J1" to="J1_S1" fromLane="0" toLane="0" via=":J1_10_0" tl="J1" linkIndex="10" dir="r" state="O"/>
    <connection from="W_J1" to="J1_J2" fromLane="0" toLane="0" via=":J1_11_0" tl="J1" linkIndex="11" dir="s" state="O"/>
    <connection from="W_J1" to="J1_J2" fromLane="1" toLane="1" via=":J1_11_1" tl="J1" linkIndex="12" dir="s" state="O"/>
    <connection from="W_J1" to="J1_N1" fromLane="1" toLane="0" via=":J1_13_0" tl="J1" linkIndex="13" dir="l" state="o"/>

    <connection from=":J1_0" to="J1_W" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_1" to="J1_S1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_2" to="J1_J2" fromLane="0" toLane="1" via=":J1_14_0" dir="l" state="m"/>
    <connection from=":J1_14" to="J1_J2" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J1_3" to="J1_N1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_4" to="J1_W" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_4" to="J1_W" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J1_6" to="J1_S1" fromLane="0" toLane="0" via=":J1_15_0" dir="l" state="m"/>
    <connection from=":J1_15" to="J1_S1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J1_7" to="J1_J2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_8" to="J1_N1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_9" to="J1_W" fromLane="0" toLane="1" via=":J1_16_0" dir="l" state="m"/>
    <connection from=":J1_16" to="J1_W" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J1_10" to="J1_S1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J1_11" to="J1_J2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J1_11" to="J1_J2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J1_13" to="J1_N1" fromLane="0" toLane="0" via=":J1_17_0" dir="l" state="m"/>
    <connection from=":J1_17" to="J1_N1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J2_0" to="J2_J1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_1" to="J2_S2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_2" to="J2_E" fromLane="0" toLane="1" via=":J2_14_0" dir="l" state="m"/>
    <connection from=":J2_14" to="J2_E" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_3" to="J2_N2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_4" to="J2_J1" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_6" to="J2_S2" fromLane="0" toLane="0" via=":J2_15_0" dir="l" state="m"/>
    <connection from=":J2_15" to="J2_S2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":J2_7" to="J2_E" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_8" to="J2_N2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_9" to="J2_J1" fromLane="0" toLane="1" via=":J2_16_0" dir="l" state="m"/>
    <connection from=":J2_16" to="J2_J1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":J2_10" to="J2_S2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":J2_11" to="J2_E" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":J2_11" to="J2_E" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":J2_13" to="J2_N2" fromLane="0" toLane="0" via=":J2_17_0" dir="l" state="m"/>
    <connection from=":J2_17" to="J2_N2" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
