<?xml version="1.0" encoding="UTF-8"?>
<!-- Demand of the crossing: SUMO-driven humans (HVs) drawn from a vType distribution, the AV type,
     and the routes both use. AVs are added per episode by the environment (count and departure
     window in scenario.toml); HVs come from the flows below, randomised by the SUMO seed. -->
<routes>
    <!-- Human drivers that differ in desired speed, imperfection, headway, gap acceptance at the
         minor road (jmTimegapMinor) and impatience. -->
    <vTypeDistribution id="hv">
        <vType id="hv_calm" probability="0.35" vClass="passenger" accel="2.2" decel="4.5" sigma="0.3"
               tau="1.4" speedFactor="0.9" speedDev="0.05" jmTimegapMinor="1.5" impatience="0.0" color="0.3,0.6,1"/>
        <vType id="hv_average" probability="0.40" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5"
               tau="1.0" speedFactor="1.0" speedDev="0.1" jmTimegapMinor="1.0" impatience="0.2" color="0.2,0.4,0.9"/>
        <vType id="hv_hurried" probability="0.20" vClass="passenger" accel="3.0" decel="5.0" sigma="0.6"
               tau="0.8" speedFactor="1.1" speedDev="0.1" jmTimegapMinor="0.7" impatience="0.6" color="0.1,0.2,0.7"/>
        <vType id="hv_elderly" probability="0.05" vClass="passenger" accel="1.8" decel="4.0" sigma="0.7"
               tau="1.6" speedFactor="0.8" speedDev="0.05" jmTimegapMinor="2.0" impatience="0.0" color="0.5,0.7,1"/>
    </vTypeDistribution>

    <!-- The learning AVs. sigma=0: the policy, not SUMO's driver noise, decides. -->
    <vType id="av" vClass="passenger" accel="2.6" decel="4.5" emergencyDecel="9.0" sigma="0.0"
           tau="1.0" speedFactor="1.0" speedDev="0.0" color="1,0.3,0.1"/>

    <route id="W_E" edges="W_in E_out"/>
    <route id="W_N" edges="W_in N_out"/>
    <route id="W_S" edges="W_in S_out"/>
    <route id="E_W" edges="E_in W_out"/>
    <route id="E_S" edges="E_in S_out"/>
    <route id="E_N" edges="E_in N_out"/>
    <route id="N_S" edges="N_in S_out"/>
    <route id="N_E" edges="N_in E_out"/>
    <route id="N_W" edges="N_in W_out"/>
    <route id="S_N" edges="S_in N_out"/>
    <route id="S_W" edges="S_in W_out"/>
    <route id="S_E" edges="S_in E_out"/>

    <!-- HV flows: about 1000 veh/h in all, the east-west major road heavier. -->
    <flow id="hv_W_E" route="W_E" type="hv" begin="0" end="3600" probability="0.06" departLane="best" departSpeed="max"/>
    <flow id="hv_W_N" route="W_N" type="hv" begin="0" end="3600" probability="0.015" departLane="best" departSpeed="max"/>
    <flow id="hv_W_S" route="W_S" type="hv" begin="0" end="3600" probability="0.015" departLane="best" departSpeed="max"/>
    <flow id="hv_E_W" route="E_W" type="hv" begin="0" end="3600" probability="0.06" departLane="best" departSpeed="max"/>
    <flow id="hv_E_S" route="E_S" type="hv" begin="0" end="3600" probability="0.015" departLane="best" departSpeed="max"/>
    <flow id="hv_E_N" route="E_N" type="hv" begin="0" end="3600" probability="0.015" departLane="best" departSpeed="max"/>
    <flow id="hv_N_S" route="N_S" type="hv" begin="0" end="3600" probability="0.03" departLane="best" departSpeed="max"/>
    <flow id="hv_N_E" route="N_E" type="hv" begin="0" end="3600" probability="0.01" departLane="best" departSpeed="max"/>
    <flow id="hv_N_W" route="N_W" type="hv" begin="0" end="3600" probability="0.01" departLane="best" departSpeed="max"/>
    <flow id="hv_S_N" route="S_N" type="hv" begin="0" end="3600" probability="0.03" departLane="best" departSpeed="max"/>
    <flow id="hv_S_W" route="S_W" type="hv" begin="0" end="3600" probability="0.01" departLane="best" departSpeed="max"/>
    <flow id="hv_S_E" route="S_E" type="hv" begin="0" end="3600" probability="0.01" departLane="best" departSpeed="max"/>
</routes>
