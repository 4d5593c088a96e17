"""SUMO's codes the kernel speaks: speedMode and laneChangeMode bits, and the lights' link states."""

# speedMode bits (SUMO "Change Vehicle State"): 0 safe speed, 1 max accel, 2 max decel, 3 right of
# way outside the junction, 4 brake for red lights, 5 *disregard* right of way inside the junction.
# AVs keep only the physical accel/decel bounds; the learner, not SUMO, negotiates the crossing.
AV_SPEED_MODE = 0b100110  # = 38
# Bit 0 on top, with the env's safety shield: SUMO keeps the AV to a safe speed behind its leader
# (the same lane or the junction lane it follows), the junction's foes still the learner's.
SAFE_SPEED_BIT = 0b1
# Bit 3 on, with the shield's permissive_turns, for an AV turning where it gives way inside the
# junction (a left-turner's waiting point at a light): SUMO's right of way holds it there as its own drivers.
RIGHT_OF_WAY_BIT = 0b1000
# Bit 5 off with shield_inside_foes: SUMO keeps the AV from driving into a vehicle that has already
# entered the junction (its foe leaders there, such as a left-turner waiting at its internal stop
# point), as it does for its own drivers; foes still approaching remain the learner's (bit 3 off).
IGNORE_FOES_INSIDE_BIT = 0b100000
# Bit 4 on, with the env's safety shield: SUMO brakes for a red (or an amber it can stop for), as it
# does for its own drivers, where the shield's own hold at the line came too late.
RED_LIGHT_BIT = 0b10000
# laneChangeMode 256: no lane changes of SUMO's own; requests from the learner are carried out,
# avoiding only immediate collisions (bits 8-9 = 1).
AV_LANE_CHANGE_MODE = 0b0100000000  # = 256
# Bits 0-1 = 1 on top, with the env's safety shield: SUMO's strategic lane changes (to a lane from
# which the route goes on), unless they conflict with the learner's request. Without them an AV that
# entered an edge in a lane that does not lead its way stood at the lane's end, side by side with
# another in the mirror case, each waiting for the other's lane.
STRATEGIC_LANE_CHANGE_BIT = 0b01
# Bits 4-5 = 1, with the shield's speed_gain: SUMO's lane changes for speed (past a vehicle that
# stands in the lane), unless they conflict with the learner's request.
SPEED_GAIN_LANE_CHANGE_BIT = 0b010000
STANDING_SPEED = 0.1  # m/s, SUMO's own threshold for "waiting"
GREEN, YELLOW, RED = 0, 1, 2
# SUMO's link states: "G" priority green, "g" green that gives way, "s" go after a stop, "o"/"O" a
# light blinking or off (the junction's own right of way), amber, red, "u" red-amber.
SIGNAL_STATES = {
    "G": GREEN,
    "g": GREEN,
    "s": GREEN,
    "o": GREEN,
    "O": GREEN,
    "y": YELLOW,
    "Y": YELLOW,
    "r": RED,
    "R": RED,
    "u": RED,
}
