#!/usr/bin/env python3
"""The heading error a calibration alone causes on the emulator, without measurement noise.

  calibration_error.py TRUTH CALIBRATION [HEADING...]

TRUTH: the emulator's --truth file (its distortion D = scale·(I + K)·X̂ + bias in µT, the field's
inclination). CALIBRATION: `ahrsctl --json calibrate`'s output (its `physical` correction,
B = soft_iron·(D - hard_iron_ut)). For each heading (default: the swing's eight, 350, 35, ...,
305) the board is level, the true field is rotated to that heading, distorted as the emulator
distorts it, corrected as the calibration corrects it, and its heading taken as the board takes
it (level: atan2(-B_y, B_x)). Prints one JSON object: per-heading error (reference - computed,
degrees), its RMS and max |error|. The swing's measured error is this plus the noise of the
readings it averages.
"""
import json
import math
import sys


def find_physical(cal):
    """The calibration's `physical` object, wherever ahrsctl's JSON nests it."""
    if isinstance(cal, dict):
        if "hard_iron_ut" in cal and "soft_iron" in cal:
            return cal
        for v in cal.values():
            p = find_physical(v)
            if p is not None:
                return p
    elif isinstance(cal, list):
        for v in cal:
            p = find_physical(v)
            if p is not None:
                return p
    return None


def matvec(m, v):
    return [sum(m[r][k] * v[k] for k in range(3)) for r in range(3)]


def errors(truth, phys, headings):
    dist = truth["distortion"]
    kd, bd, scale = dist["K"], dist["bias"], dist["scale"]
    incl = math.radians(truth["field"].get("inclination", 70.0))
    a, hard = phys["soft_iron"], phys["hard_iron_ut"]
    out = []
    for h in headings:
        psi = math.radians(h)
        x = [math.cos(incl) * math.cos(psi), -math.cos(incl) * math.sin(psi), math.sin(incl)]
        d = [scale * (x[r] + sum(kd[r][k] * x[k] for k in range(3))) + bd[r] for r in range(3)]
        b = matvec(a, [d[r] - hard[r] for r in range(3)])
        got = math.degrees(math.atan2(-b[1], b[0]))
        out.append((h - got + 180.0) % 360.0 - 180.0)
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    truth = json.load(open(sys.argv[1]))
    phys = find_physical(json.load(open(sys.argv[2])))
    if phys is None:
        sys.exit(f"calibration_error.py: {sys.argv[2]}: no physical correction (hard_iron_ut, soft_iron)")
    headings = [float(h) for h in sys.argv[3:]] or [350, 35, 80, 125, 170, 215, 260, 305]
    e = errors(truth, phys, headings)
    rms = math.sqrt(sum(v * v for v in e) / len(e))
    print(json.dumps({"headings": headings, "error": e, "rms": rms, "max": max(abs(v) for v in e)}))


if __name__ == "__main__":
    main()
