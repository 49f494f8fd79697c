#!/usr/bin/env python3
"""Writes examples/take.csv: a synthetic 100-frame, 60 fps performance in the layout of a Live
Link Face CSV export (Timecode, BlendShapeCount, the 52 ARKit blendshapes, head and eye angles).
Deterministic; no real capture ships with furrow, so this stands in for one."""
import math
import os

ARKIT = ("EyeBlinkLeft EyeLookDownLeft EyeLookInLeft EyeLookOutLeft EyeLookUpLeft EyeSquintLeft "
         "EyeWideLeft EyeBlinkRight EyeLookDownRight EyeLookInRight EyeLookOutRight EyeLookUpRight "
         "EyeSquintRight EyeWideRight JawForward JawRight JawLeft JawOpen MouthClose MouthFunnel "
         "MouthPucker MouthRight MouthLeft MouthSmileLeft MouthSmileRight MouthFrownLeft "
         "MouthFrownRight MouthDimpleLeft MouthDimpleRight MouthStretchLeft MouthStretchRight "
         "MouthRollLower MouthRollUpper MouthShrugLower MouthShrugUpper MouthPressLeft "
         "MouthPressRight MouthLowerDownLeft MouthLowerDownRight MouthUpperUpLeft MouthUpperUpRight "
         "BrowDownLeft BrowDownRight BrowInnerUp BrowOuterUpLeft BrowOuterUpRight CheekPuff "
         "CheekSquintLeft CheekSquintRight NoseSneerLeft NoseSneerRight TongueOut").split()
HEAD = "HeadYaw HeadPitch HeadRoll LeftEyeYaw LeftEyePitch LeftEyeRoll RightEyeYaw RightEyePitch RightEyeRoll".split()


def bump(f, start, peak, end):
    """0 before start, smooth rise to 1 at peak, smooth fall to 0 at end."""
    if f <= start or f >= end:
        return 0.0
    t = (f - start) / (peak - start) if f < peak else (end - f) / (end - peak)
    return t * t * (3 - 2 * t)


def main():
    rows = []
    for f in range(100):
        w = dict.fromkeys(ARKIT, 0.0)
        smile = bump(f, 0, 30, 70)
        w["MouthSmileLeft"] = 0.9 * smile
        w["MouthSmileRight"] = 0.8 * smile
        w["CheekSquintLeft"] = w["CheekSquintRight"] = 0.5 * smile
        brows = bump(f, 15, 35, 55)
        w["BrowInnerUp"] = 0.9 * brows
        w["BrowOuterUpLeft"] = w["BrowOuterUpRight"] = 0.7 * brows
        blink = max(bump(f, 38, 41, 44), bump(f, 84, 87, 90))
        w["EyeBlinkLeft"] = w["EyeBlinkRight"] = blink
        w["JawOpen"] = 0.6 * bump(f, 48, 58, 70)
        frown = bump(f, 70, 82, 99)
        w["MouthFrownLeft"] = w["MouthFrownRight"] = 0.7 * frown
        w["BrowDownLeft"] = w["BrowDownRight"] = 0.8 * frown
        w["NoseSneerLeft"] = w["NoseSneerRight"] = 0.3 * frown
        w["EyeLookInLeft"] = 0.2 * math.sin(f / 9.0) ** 2  # no expression of ICT's: a warning
        head = [0.05 * math.sin(f / 20.0), 0.03 * math.sin(f / 13.0), 0.0] + [0.0] * 6
        seconds = f / 60.0
        tc = "00:00:%02d:%02d.%03d" % (int(seconds), f % 60, 0)
        rows.append([tc, "61"] + ["%.6f" % w[n] for n in ARKIT] + ["%.6f" % h for h in head])
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "take.csv")
    with open(path, "w") as out:
        out.write(",".join(["Timecode", "BlendShapeCount"] + ARKIT + HEAD) + "\n")
        for r in rows:
            out.write(",".join(r) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
