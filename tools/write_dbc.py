"""Writes python/dav/server/data/dav.dbc, the CAN layout of Dav's ACUs (thesis 2.6.1): the
eleven ACUs as nodes with the bus each sits on, and per joint a setpoint message from CANPC
and a feedback message from its ACU. The DBC file, not this script, is what the gateway,
the ACUs and the joint drivers read (with cantools); run this only to change the layout.

.venv/bin/python tools/write_dbc.py
"""

from __future__ import annotations

from pathlib import Path

from dav.body.model import joints

OUT = Path(__file__).resolve().parents[1] / "python" / "dav" / "server" / "data" / "dav.dbc"

SETPOINT, FEEDBACK = 0x100, 0x300  # + the joint's index: setpoints win arbitration

# Thesis 2.6.1, Fig. 2.17: the buses' membership and the joints of each ACU. The text gives
# the torso's two joints and both arms' first joints to "NeckCB" and nothing to the neck's
# three; NeckCB sits on Can2 beside HeadCB and TorsoCB on Can0, so we read the names as
# swapped: TorsoCB drives the torso and the arms' first joints, NeckCB the neck. The hands
# have no joint list in the thesis; five flexions each, as the body's data file assumes.
ACUS = {
    "TorsoCB": (0, ["torso_roll", "torso_pitch", "left_arm_1", "right_arm_1"]),
    "R_ChestCB": (0, ["right_arm_2", "right_arm_3", "right_arm_4"]),
    "R_ArmCB": (0, ["right_arm_5", "right_arm_6", "right_arm_7"]),
    "R_HandCB": (0, [f"right_{f}" for f in ("thumb", "index", "middle", "ring", "little")]),
    "L_ChestCB": (1, ["left_arm_2", "left_arm_3", "left_arm_4"]),
    "L_ArmCB": (1, ["left_arm_5", "left_arm_6", "left_arm_7"]),
    "L_HandCB": (1, [f"left_{f}" for f in ("thumb", "index", "middle", "ring", "little")]),
    "NeckCB": (2, ["neck_roll", "neck_pitch", "neck_yaw"]),
    "HeadCB": (2, ["eye_tilt", "eye_pan_left", "eye_pan_right", "mouth", "brows"]),
    "L_BaseCB": (3, ["base_steer_1", "base_roll_1", "base_steer_2", "base_roll_2"]),
    "R_BaseCB": (3, ["base_steer_3", "base_roll_3", "base_steer_4", "base_roll_4"]),
}

POSITION = 'SG_ Position : 0|32@1- (1e-06,0) [-2147.483648|2147.483647] "rad" {to}'
VELOCITY = 'SG_ Velocity : 32|16@1- (0.001,0) [-32.768|32.767] "rad/s" {to}'


def dbc() -> str:
    index = {name: k for k, name in enumerate(joints())}
    lines = ['VERSION "dav-acus-1"', "", "NS_ :", "", "BS_:", ""]
    lines += ["BU_: CANPC " + " ".join(ACUS), ""]
    values = []
    for acu, (_, names) in ACUS.items():
        for joint in names:
            k = index[joint]
            lines += [f"BO_ {SETPOINT + k} Setpoint_{joint}: 8 CANPC"]
            lines += [" " + POSITION.format(to=acu), " " + VELOCITY.format(to=acu)]
            lines += [f' SG_ Mode : 48|8@1+ (1,0) [0|2] "" {acu}', ""]
            lines += [f"BO_ {FEEDBACK + k} Feedback_{joint}: 8 {acu}"]
            lines += [" " + POSITION.format(to="CANPC"), " " + VELOCITY.format(to="CANPC")]
            lines += [' SG_ Current : 48|16@1- (0.001,0) [-32.768|32.767] "A" CANPC', ""]
            values.append(f'VAL_ {SETPOINT + k} Mode 0 "Off" 1 "Position" 2 "Velocity" ;')
    lines += ['CM_ "Dav\'s ACUs (thesis 2.6.1): setpoints from CANPC, feedback from the ACUs";']
    lines += ['BA_DEF_ "Baudrate" INT 0 1000000;', 'BA_DEF_ BU_ "Bus" INT 0 3;']
    lines += ['BA_DEF_DEF_ "Baudrate" 1000000;', 'BA_DEF_DEF_ "Bus" 0;', 'BA_ "Baudrate" 1000000;']
    lines += [f'BA_ "Bus" BU_ {acu} {bus};' for acu, (bus, _) in ACUS.items()]
    return "\n".join(lines + values) + "\n"


if __name__ == "__main__":
    OUT.write_text(dbc())
    print(f"wrote {OUT}")
