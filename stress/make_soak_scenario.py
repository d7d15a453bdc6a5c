#!/usr/bin/env python3
"""Write stress/soak.scenario: a 1-hour tank run for dexmon-sim made of six identical
10-minute cycles (plateaus 0.01, 45, 85, 112 MPa with ramps at rest between them; moves and
fast-move tests on the 0.01 and 45 MPa plateaus only). Run it after changing the cycle; the
file is committed so `make soak` needs no Python to make its log.

usage: stress/make_soak_scenario.py [OUT] [--cycles N]"""
import sys

HEAD = """\
# soak: a simulated 1-hour pressure-tank run for `make soak` (stress/README.md), written by
# stress/make_soak_scenario.py. {n} identical {c}-s cycles, 22# hydraulic oil, seed 3600.
# Each cycle (times from its start):
#   0-90 s     0.01 MPa: rest, fast-move test at 20 s, point-to-point moves 40-85 s
#   90-120 s   ramp to 45 MPa at rest
#   120-200 s  45 MPa: rest, half-speed moves to (-15 30 -20 15 45 -30) and back (140-190 s)
#   200-260 s  ramp to 85 MPa at rest   (alarms raised: DEXTERITY_LOW warning, TORQUE #6)
#   260-320 s  85 MPa at rest
#   320-360 s  ramp to 112 MPa at rest  (DEXTERITY_LOW critical, TORQUE #5, #4, DEPTH_RATING)
#   360-420 s  112 MPa at rest
#   420-480 s  ramp down to 45 MPa      (every alarm returns to normal)
#   480-540 s  45 MPa, then ramp down to 0.01 MPa at rest
#   540-600 s  0.01 MPa: fast-move test at 545 s, rest
# Moves happen only where no alarm threshold is near; the alarm expectations are derived
# from the pressure profile by stress/soak_check.py (dexmon eval at the rest posture).
duration_s {d}
seed 3600
oil hydraulic_22
posture_deg 0 30 -30 0 45 0
encoder_noise_counts 0.3
accel_limit_rad_s2 2.0
temperature 0 2.0
"""

# (t_s within the cycle, p_mpa): the cycle starts and ends at 0.01 MPa.
PRESSURE = [(0, 0.01), (90, 0.01), (120, 45), (200, 45), (260, 85), (320, 85), (360, 112),
            (420, 112), (480, 45), (510, 45), (540, 0.01)]
Q_TYP = "0 30 -30 0 45 0"
EVENTS = [(20, "fast_test 1.0 2.5"),
          (40, "move 20 40 -40 10 50 20"),
          (55, "move -20 20 -20 -10 40 -20"),
          (70, "move 30 50 -60 20 60 30"),
          (80, "move " + Q_TYP),
          (140, "move -15 30 -20 15 45 -30 0.5"),
          (160, "move " + Q_TYP + " 0.5"),
          (170, "move -15 30 -20 15 45 -30 0.5"),
          (185, "move " + Q_TYP + " 0.5"),
          (545, "fast_test 1.0 2.5")]
CYCLE_S = 600


def main():
    args = [a for a in sys.argv[1:]]
    cycles = 6
    if "--cycles" in args:
        i = args.index("--cycles")
        cycles = int(args[i + 1])
        del args[i:i + 2]
    out = args[0] if args else "stress/soak.scenario"
    lines = [HEAD.format(n=cycles, c=CYCLE_S, d=cycles * CYCLE_S)]
    for k in range(cycles):
        t0 = k * CYCLE_S
        lines.append(f"# cycle {k + 1}: {t0}-{t0 + CYCLE_S} s")
        for t, p in PRESSURE:
            if k > 0 and t == 0:
                continue  # the previous cycle's last breakpoint holds 0.01 MPa
            lines.append(f"pressure {t0 + t} {p:g}")
        for t, ev in EVENTS:
            lines.append(f"at {t0 + t} {ev}")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
