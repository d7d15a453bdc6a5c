#!/usr/bin/env python3
"""Write deepsea_drive_j1.dcf .. _j6.dcf: the drive's EDS (deepsea_drive.eds) configured for
each joint of the simulated arm, as dexmon-sim --protocol canopen uses them
(firmware/sim/README.md): node id = joint, and a ParameterValue for the objects that differ
per joint, the gear ratio 0x6091.1 and the motor rated torque 0x6076 (the nominal torque
constant tau_mot_max / 10 A times the rated current 0x6075 = 5 A). Deterministic (no dates):
run it after editing the EDS, `python3 examples/canopen/make_dcfs.py`."""
import configparser
import os

HERE = os.path.dirname(os.path.abspath(__file__))
EDS = "deepsea_drive.eds"
# joint: {section: ParameterValue}
JOINTS = {
    1: {"6091sub1": 160, "6076": 1500},
    2: {"6091sub1": 160, "6076": 3000},
    3: {"6091sub1": 160, "6076": 2000},
    4: {"6091sub1": 100, "6076": 750},
    5: {"6091sub1": 100, "6076": 750},
    6: {"6091sub1": 100, "6076": 400},
}


def dcf(joint, values):
    ini = configparser.ConfigParser(interpolation=None)
    ini.optionxform = str  # CiA 306 keys are case-sensitive as written
    ini.read(os.path.join(HERE, EDS))
    name = f"deepsea_drive_j{joint}.dcf"
    ini["FileInfo"]["FileName"] = name
    ini["FileInfo"]["Description"] += f", configured as joint {joint}"
    ini["DeviceComissioning"] = {"NodeID": str(joint), "NodeName": f"joint{joint}", "Baudrate": "1000",
                                 "NetNumber": "1", "NetworkName": "arm", "CANopenManager": "0",
                                 "LSS_SerialNumber": "0"}
    for section, value in values.items():
        ini[section]["ParameterValue"] = str(value)
    with open(os.path.join(HERE, name), "w") as f:
        ini.write(f, space_around_delimiters=False)


if __name__ == "__main__":
    for joint, values in JOINTS.items():
        dcf(joint, values)
