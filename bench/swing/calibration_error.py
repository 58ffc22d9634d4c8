#!/usr/bin/env python3
"""The heading error a calibration alone causes on the emulator, without measurement noise.

  calibration_error.py [--tilt DEG] TRUTH CALIBRATION [HEADING...]

TRUTH: the emulator's --truth file (its distortion D = scale·(I + K)·X̂ + bias in µT, the field's
inclination). CALIBRATION: `ahrsctl --json calibrate`'s output (its `physical` correction,
B = soft_iron·(D - hard_iron_ut)), or `magcal fit`'s of a recording in µT (corrected = D - K·D
- bias). For each heading (default: the swing's eight, 350, 35, ...,
305) the board is level, the true field is rotated to that heading, distorted as the emulator
distorts it, corrected as the calibration corrects it, and its heading taken as the board takes
it (level: atan2(-B_y, B_x)). Prints one JSON object: per-heading error (reference - computed,
degrees), its RMS and max |error|. The swing's measured error is this plus the noise of the
readings it averages.

--tilt DEG scores the calibration at tilt too, as a vehicle that only yaws meets it: at every
pitch and roll of {-DEG, 0, +DEG} (nine attitudes) and every heading (default 0, 10, ..., 350),
the field is rotated into the tilted board, distorted and corrected, then levelled with the known
pitch and roll (a perfect accelerometer) before its heading is taken. A calibration that leaves
the vertical axis wrong shows here, not level. "error" is then per attitude and heading.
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


def magcal_physical(doc):
    """magcal fit's correction, corrected = D - K·D - bias (input units, µT), as soft_iron =
    I - K and hard_iron_ut = (I - K)⁻¹·bias; None for anything else."""
    if not (isinstance(doc, dict) and "K" in doc and "bias" in doc and doc.get("input_unit") == "uT"):
        return None
    k, b = doc["K"], doc["bias"]
    a = [[(1.0 if r == c else 0.0) - k[r][c] for c in range(3)] for r in range(3)]
    h = [0.0, 0.0, 0.0]
    for r in range(3):  # I - K is lower triangular
        h[r] = (b[r] - sum(a[r][c] * h[c] for c in range(r))) / a[r][r]
    return {"soft_iron": a, "hard_iron_ut": h}


def matvec(m, v):
    return [sum(m[r][k] * v[k] for k in range(3)) for r in range(3)]


def rot_x(a):  # level from body about x (roll)
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(a):  # level from body about y (pitch)
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def transpose(m):
    return [[m[c][r] for c in range(3)] for r in range(3)]


def errors_at(truth, phys, headings, pitch_deg, roll_deg):
    """Heading errors (degrees) of the correction at one attitude. Level (0, 0) is exactly the
    untilted computation: the rotations are then the identity, whose products are exact."""
    dist = truth["distortion"]
    kd, bd, scale = dist["K"], dist["bias"], dist["scale"]
    incl = math.radians(truth["field"].get("inclination", 70.0))
    a, hard = phys["soft_iron"], phys["hard_iron_ut"]
    ry, rx = rot_y(math.radians(pitch_deg)), rot_x(math.radians(roll_deg))
    to_body = transpose([[sum(ry[r][k] * rx[k][c] for k in range(3)) for c in range(3)]
                         for r in range(3)])
    out = []
    for h in headings:
        psi = math.radians(h)
        level = [math.cos(incl) * math.cos(psi), -math.cos(incl) * math.sin(psi), math.sin(incl)]
        x = matvec(to_body, level)
        d = [scale * (x[r] + sum(kd[r][k] * x[k] for k in range(3))) + bd[r] for r in range(3)]
        b = matvec(transpose(to_body), matvec(a, [d[r] - hard[r] for r in range(3)]))
        got = math.degrees(math.atan2(-b[1], b[0]))
        out.append((h - got + 180.0) % 360.0 - 180.0)
    return out


def errors(truth, phys, headings):
    return errors_at(truth, phys, headings, 0.0, 0.0)


def errors_tilted(truth, phys, headings, tilt_deg):
    out = []
    for pitch in (-tilt_deg, 0.0, tilt_deg):
        for roll in (-tilt_deg, 0.0, tilt_deg):
            out += errors_at(truth, phys, headings, pitch, roll)
    return out


def main():
    args = sys.argv[1:]
    tilt = None
    if args[:1] == ["--tilt"]:
        if len(args) < 2:
            sys.exit("calibration_error.py: --tilt needs degrees")
        try:
            tilt = float(args[1])
        except ValueError:
            sys.exit(f"calibration_error.py: --tilt {args[1]}: not a number of degrees")
        if not 0.0 <= tilt <= 80.0:
            sys.exit(f"calibration_error.py: --tilt {args[1]}: not within 0..80 degrees")
        args = args[2:]
    if len(args) < 2:
        sys.exit(__doc__)
    docs = []
    for path in args[:2]:
        try:
            with open(path) as f:
                docs.append(json.load(f))
        except (OSError, ValueError) as e:
            sys.exit(f"calibration_error.py: {path}: {e}")
    truth = docs[0]
    phys = find_physical(docs[1]) or magcal_physical(docs[1])
    if phys is None:
        sys.exit(f"calibration_error.py: {args[1]}: no physical correction (hard_iron_ut, soft_iron)")
    try:
        headings = [float(h) for h in args[2:]]
    except ValueError as e:
        sys.exit(f"calibration_error.py: a heading is not a number: {e}")
    if tilt is None:
        headings = headings or [350, 35, 80, 125, 170, 215, 260, 305]
        e = errors(truth, phys, headings)
    else:
        headings = headings or [10.0 * i for i in range(36)]
        e = errors_tilted(truth, phys, headings, tilt)
    rms = math.sqrt(sum(v * v for v in e) / len(e))
    out = {"headings": headings, "error": e, "rms": rms, "max": max(abs(v) for v in e)}
    if tilt is not None:
        out["tilt_deg"] = tilt
    print(json.dumps(out))


if __name__ == "__main__":
    main()
