#!/usr/bin/env python3
"""The station's batch report: report.html, report.csv and its images, from a batch folder.

    station_report.py BATCH-DIR OUT-DIR

BATCH-DIR is the folder the station writes (daemon/station/README.md, "Batch folder"):
batch.json, and per board boards/SERIAL/result.json with, when present, the daemon's
dataset.csv, calibration.json and swing.csv. A board whose files are missing still has its row;
its plots say what is missing. Exit 0 when written, 2 on a batch folder it cannot read (the
message names the file), 3 without matplotlib.
"""
import csv
import html
import json
import math
import os
import sys
import tempfile

# matplotlib keeps a font cache: in a directory of our own (a home directory may be read-only),
# the same for every run, as building the cache takes seconds.
os.environ.setdefault("MPLCONFIGDIR",
                      os.path.join(tempfile.gettempdir(), f"station_report_mpl_{os.getuid()}"))
try:
    import matplotlib  # noqa: E402

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:
    print("report: matplotlib is not installed (Debian python3-matplotlib; scripts/setup "
          "installs it)", file=sys.stderr)
    sys.exit(3)

PASS_COLOUR, FAIL_COLOUR, MISSING_COLOUR = "#2e7d32", "#c62828", "#9e9e9e"

# The report's columns: (CSV/HTML heading, how to get it from a row). One table for both files.
COLUMNS = [
    ("serial", lambda r: r["serial"]),
    ("verdict", lambda r: r["verdict"]),
    ("failed_step", lambda r: r["failed_step"]),
    ("reason", lambda r: r["reason"]),
    ("run_id", lambda r: r["run_id"]),
    ("operator_scan", lambda r: r["operator_scan"]),
    ("firmware", lambda r: r["firmware"]),
    ("hard_iron_x_ut", lambda r: r["hard_iron"][0] if r["hard_iron"] else None),
    ("hard_iron_y_ut", lambda r: r["hard_iron"][1] if r["hard_iron"] else None),
    ("hard_iron_z_ut", lambda r: r["hard_iron"][2] if r["hard_iron"] else None),
    ("hard_iron_ut", lambda r: r["hard_iron_norm"]),
    ("field_ut", lambda r: r["field_ut"]),
    ("residual_rms_ut", lambda r: r["residual_rms_ut"]),
    ("residual_rms_percent", lambda r: r["residual_rms_percent"]),
    ("coverage", lambda r: r["coverage"]),
    ("swing_rms_deg", lambda r: r["swing_rms_deg"]),
    ("swing_max_deg", lambda r: r["swing_max_deg"]),
    ("started_utc", lambda r: r["started_utc"]),
    ("finished_utc", lambda r: r["finished_utc"]),
]


class BatchError(Exception):
    """A batch folder that cannot be read: the message names the file."""


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise BatchError(f"{path}: missing") from None
    except (OSError, ValueError) as e:
        raise BatchError(f"{path}: not readable JSON: {e}") from None


def number(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def board_row(board_dir, serial):
    """One board's row: its result.json's fields, or a row saying the result is missing."""
    row = {k: "" for k, _ in COLUMNS}
    row.update(serial=serial, dir=board_dir, problems=[])
    try:
        res = read_json(os.path.join(board_dir, "result.json"))
        if not isinstance(res, dict):
            raise BatchError(os.path.join(board_dir, "result.json") + ": not a JSON object")
    except BatchError as e:
        res = {}
        row["problems"].append(str(e))
        row.update(verdict="NO RESULT", reason=str(e))
    for key in ("run_id", "verdict", "failed_step", "reason", "operator_scan", "firmware",
                "started_utc", "finished_utc"):
        if isinstance(res.get(key), str):
            row[key] = res[key]
    if res.get("serial") and res["serial"] != serial:
        row["problems"].append(f"result.json names serial {res['serial']}")
    for key in ("field_ut", "residual_rms_ut", "residual_rms_percent", "coverage", "swing_rms_deg",
                "swing_max_deg"):
        row[key] = number(res.get(key))
    hi = res.get("hard_iron_ut")
    ok = isinstance(hi, list) and len(hi) == 3 and all(number(v) is not None for v in hi)
    row["hard_iron"] = [float(v) for v in hi] if ok else None
    row["hard_iron_norm"] = math.sqrt(sum(v * v for v in row["hard_iron"])) if ok else None
    return row


def read_dataset(path):
    """The daemon's dataset.csv: a '#' preamble (mag: counts of U uT), then mx,my,mz,... in
    counts. Returns the magnetometer samples in uT."""
    scale = None
    points = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if line.startswith("#"):
                words = line[1:].split()
                if len(words) >= 5 and words[0] == "mag:" and words[1:3] == ["counts", "of"]:
                    scale = float(words[3])
                continue
            if not line or line.startswith("mx"):
                continue
            cells = line.split(",")
            points.append([float(c) for c in cells[:3]])
    if scale is None:
        raise ValueError("no '# mag: counts of U uT' line in its preamble")
    return [[v * scale for v in p] for p in points]


def correct(points, cal):
    """The calibration applied: B = soft_iron (D - hard_iron_ut) from its 'physical' part, else
    D - K D - bias (the project's convention, hostcal correction.hpp)."""
    ph = cal.get("physical")
    if isinstance(ph, dict) and "soft_iron" in ph and "hard_iron_ut" in ph:
        w, h = ph["soft_iron"], ph["hard_iron_ut"]
        return [[sum(w[r][k] * (p[k] - h[k]) for k in range(3)) for r in range(3)] for p in points]
    k, b = cal["K"], cal["bias"]
    return [[p[r] - sum(k[r][j] * p[j] for j in range(3)) - b[r] for r in range(3)] for p in points]


def missing_figure(path, title, why):
    fig, ax = plt.subplots(figsize=(7.5, 2.6))
    ax.set_axis_off()
    ax.set_title(title)
    ax.text(0.5, 0.5, why, ha="center", va="center", fontsize=13, color=FAIL_COLOUR, wrap=True,
            transform=ax.transAxes)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return why


def cloud_figure(row, path):
    """Raw and corrected field, three projections, with the corrected field's sphere. Returns
    what is missing (None when both clouds are drawn)."""
    title = f"{row['serial']}: field, raw and corrected (uT)"
    try:
        raw = read_dataset(os.path.join(row["dir"], "dataset.csv"))
    except FileNotFoundError:
        return missing_figure(path, title, "dataset.csv missing: no field cloud")
    except (OSError, ValueError) as e:
        return missing_figure(path, title, f"dataset.csv unreadable: {e}")
    try:
        cor = correct(raw, read_json(os.path.join(row["dir"], "calibration.json")))
    except BatchError as e:
        cor, note = None, "calibration.json " + ("missing" if "missing" in str(e) else "unreadable")
    except (KeyError, IndexError, TypeError):
        cor, note = None, "calibration.json has no physical/K/bias"
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.6))
    for ax, (i, j, name) in zip(axes, [(0, 1, "X-Y"), (0, 2, "X-Z"), (1, 2, "Y-Z")]):
        ax.scatter([p[i] for p in raw], [p[j] for p in raw], s=2, c=MISSING_COLOUR, label="raw")
        if cor:
            ax.scatter([p[i] for p in cor], [p[j] for p in cor], s=2, c="#1565c0",
                       label="corrected")
            if row["field_ut"]:
                ax.add_patch(plt.Circle((0, 0), row["field_ut"], fill=False, ls="--", color="k",
                                        lw=0.8))
        ax.set_title(name)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8, markerscale=4)
    fig.suptitle(title if cor else f"{title} ({note})")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return None if cor else note


def read_swing(path):
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "reference_deg" not in rows[0] or "error_deg" not in rows[0]:
        raise ValueError("no reference_deg,error_deg columns")
    return sorted((float(r["reference_deg"]), float(r["error_deg"])) for r in rows)


def swing_figure(row, path):
    title = f"{row['serial']}: compass swing deviation"
    try:
        pts = read_swing(os.path.join(row["dir"], "swing.csv"))
    except FileNotFoundError:
        return missing_figure(path, title, "swing.csv missing: no deviation curve")
    except (OSError, ValueError) as e:
        return missing_figure(path, title, f"swing.csv unreadable: {e}")
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color="#1565c0")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 45))
    ax.set_xlabel("reference heading (deg)")
    ax.set_ylabel("deviation (deg)")
    rms, mx = row["swing_rms_deg"], row["swing_max_deg"]
    if rms is not None and mx is not None:
        title += f": RMS {rms:.2f} deg, max {mx:.2f} deg"
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return None


def yield_figure(rows, path):
    passed = sum(r["verdict"] == "PASS" for r in rows)
    failed = sum(r["verdict"] == "FAIL" for r in rows)
    other = len(rows) - passed - failed
    steps = {}
    for r in rows:
        if r["verdict"] == "FAIL":
            steps[r["failed_step"] or "?"] = steps.get(r["failed_step"] or "?", 0) + 1
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.2))
    a.bar(["PASS", "FAIL", "no result"], [passed, failed, other],
          color=[PASS_COLOUR, FAIL_COLOUR, MISSING_COLOUR])
    pct = 100.0 * passed / len(rows) if rows else 0.0
    a.set_title(f"yield {pct:.0f}%: {passed} of {len(rows)} passed")
    a.yaxis.get_major_locator().set_params(integer=True)
    b.barh(list(steps) or ["(no failures)"], list(steps.values()) or [0], color=FAIL_COLOUR)
    b.set_title("failures by step")
    b.xaxis.get_major_locator().set_params(integer=True)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def profile_limits(batch):
    """The profile's limits the distributions show, when its text is the station's JSON profile
    (limits.residual_max_percent, limits.hard_iron_max_ut, swing.rms_max_deg)."""
    prof = batch.get("profile") if isinstance(batch.get("profile"), dict) else {}
    try:
        p = json.loads(prof.get("text", ""))
    except (TypeError, ValueError):
        return {}
    if not isinstance(p, dict):
        return {}
    limits = p.get("limits") if isinstance(p.get("limits"), dict) else {}
    swing = p.get("swing") if isinstance(p.get("swing"), dict) else {}
    found = {"residual_rms_percent": number(limits.get("residual_max_percent")),
             "hard_iron_norm": number(limits.get("hard_iron_max_ut")),
             "swing_rms_deg": number(swing.get("rms_max_deg"))}
    return {k: v for k, v in found.items() if v is not None}


def distribution_figure(rows, key, label, path, limit=None):
    values = [(r[key], r["verdict"] == "PASS") for r in rows if r.get(key) is not None]
    if not values:
        return missing_figure(path, label, f"no board has a {label}")
    fig, ax = plt.subplots(figsize=(5, 3.2))
    bins = min(20, max(5, len(values)))
    lo, hi = min(v for v, _ in values), max(v for v, _ in values)
    edges = [lo + (hi - lo) * i / bins for i in range(bins + 1)] if hi > lo else bins
    ax.hist([[v for v, p in values if p], [v for v, p in values if not p]], bins=edges,
            stacked=True, color=[PASS_COLOUR, FAIL_COLOUR], label=["PASS", "FAIL"])
    ax.set_xlabel(label)
    ax.set_ylabel("boards")
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_title(f"{label}: {len(values)} boards")
    if limit is not None:
        ax.axvline(limit, color="k", ls="--", lw=1, label=f"profile limit {limit:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def cell_text(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_csv(rows, path):
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f)
        w.writerow([name for name, _ in COLUMNS])
        for r in rows:
            w.writerow(["" if get(r) is None else get(r) for _, get in COLUMNS])


def file_name(serial):
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in serial) or "unknown"


def html_page(batch, rows, images):
    e = html.escape
    prof = batch.get("profile") if isinstance(batch.get("profile"), dict) else {}
    passed = sum(r["verdict"] == "PASS" for r in rows)
    head = "".join(f"<th>{e(n)}</th>" for n, _ in COLUMNS)
    body = []
    for r in rows:
        cls = {"PASS": "pass", "FAIL": "fail"}.get(r["verdict"], "missing")
        cells = "".join(f"<td>{e(cell_text(get(r)))}</td>" for _, get in COLUMNS)
        body.append(f'<tr class="{cls}" id="row-{e(file_name(r["serial"]))}">{cells}</tr>')
    boards = []
    for r in rows:
        notes = "".join(f"<p class='problem'>{e(p)}</p>" for p in r["problems"])
        imgs = "".join(f'<figure><img src="{e(i)}" alt="{e(a)}">'
                       f'<figcaption>{e(a)}</figcaption></figure>' for i, a in images[r["serial"]])
        boards.append(f"<section class='board'><h3>{e(r['serial'])}: {e(r['verdict'])}"
                      f"{(' at ' + e(r['failed_step'])) if r['failed_step'] else ''}</h3>"
                      f"<p>{e(r['reason'])}</p>{notes}{imgs}</section>")
    dist = "".join(f'<img src="{e(i)}" alt="{e(a)}">' for i, a in images["_batch"])
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>Batch {e(str(batch.get('batch_id', '')))}: station report</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; }}
table {{ border-collapse: collapse; font-size: 12px; }}
th, td {{ border: 1px solid #bbb; padding: 2px 5px; }}
tr.pass td:nth-child(2) {{ background: #c8e6c9; }}
tr.fail td:nth-child(2) {{ background: #ffcdd2; }}
tr.missing td:nth-child(2) {{ background: #e0e0e0; }}
img {{ max-width: 100%; margin: 4px; }} figure {{ display: inline-block; margin: 0; }}
figcaption {{ font-size: 11px; color: #555; }} .problem {{ color: {FAIL_COLOUR}; }}
.yield {{ font-size: 1.6em; }}
</style></head><body>
<h1>Batch {e(str(batch.get('batch_id', '')))}</h1>
<p>Station {e(str(batch.get('station', '')))}, profile {e(str(prof.get('name', '')))}
version {e(str(prof.get('version', '')))} (sha256 {e(str(prof.get('sha256', '')))}),
from {e(str(batch.get('started_utc', '')))} to {e(str(batch.get('finished_utc', '')))}.</p>
<p class="yield" id="yield">{passed} of {len(rows)} boards passed</p>
<h2>Batch</h2>{dist}
<h2>Boards</h2>
<div style="overflow-x: auto"><table id="boards"><thead><tr>{head}</tr></thead><tbody>
{chr(10).join(body)}
</tbody></table></div>
<h2>Per board</h2>
{chr(10).join(boards)}
<p id="images-status"></p>
<details><summary>Profile text</summary><pre>{e(str(prof.get('text', '')))}</pre></details>
<script>
// Says on the page (and in the DOM a test reads) whether every plot loaded and decoded.
window.addEventListener("load", function () {{
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; ++i) if (imgs[i].complete && imgs[i].naturalWidth > 0) ++ok;
  var p = document.getElementById("images-status");
  p.textContent = ok === imgs.length
      ? "all " + ok + " plots loaded"
      : (imgs.length - ok) + " of " + imgs.length + " plots did not load";
  document.body.setAttribute("data-images", ok + "/" + imgs.length);
}});
</script>
</body></html>
"""


def write_report(batch_dir, out_dir):
    batch = read_json(os.path.join(batch_dir, "batch.json"))
    if not isinstance(batch, dict):
        raise BatchError(os.path.join(batch_dir, "batch.json") + ": not a JSON object")
    boards_dir = os.path.join(batch_dir, "boards")
    serials = sorted(os.listdir(boards_dir)) if os.path.isdir(boards_dir) else []
    rows = [board_row(os.path.join(boards_dir, s), s) for s in serials
            if os.path.isdir(os.path.join(boards_dir, s))]
    img_dir = os.path.join(out_dir, "img")
    os.makedirs(img_dir, exist_ok=True)
    images = {"_batch": []}
    limits = profile_limits(batch)
    for name, key, label, alt in [
            ("yield", None, None, "yield"),
            ("residual", "residual_rms_percent", "residual RMS (%)", "residual"),
            ("hard_iron", "hard_iron_norm", "hard iron |h| (uT)", "hard iron"),
            ("swing_rms", "swing_rms_deg", "swing RMS (deg)", "swing RMS")]:
        path = os.path.join(img_dir, name + ".png")
        if key is None:
            yield_figure(rows, path)
        else:
            distribution_figure(rows, key, label, path, limits.get(key))
        images["_batch"].append(("img/" + name + ".png", alt))
    for r in rows:
        base = file_name(r["serial"])
        cloud = cloud_figure(r, os.path.join(img_dir, base + "_cloud.png"))
        swing = swing_figure(r, os.path.join(img_dir, base + "_swing.png"))
        # The alt text and caption say what is missing, as the plot does.
        cloud_alt = f"{r['serial']} field cloud" + (f": {cloud}" if cloud else "")
        swing_alt = f"{r['serial']} swing deviation" + (f": {swing}" if swing else "")
        images[r["serial"]] = [(f"img/{base}_cloud.png", cloud_alt),
                               (f"img/{base}_swing.png", swing_alt)]
    write_csv(rows, os.path.join(out_dir, "report.csv"))
    tmp = os.path.join(out_dir, "report.html.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(html_page(batch, rows, images))
    os.replace(tmp, os.path.join(out_dir, "report.html"))
    return rows


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    try:
        rows = write_report(argv[1], argv[2])
    except BatchError as e:
        print(f"report: {e}", file=sys.stderr)
        return 2
    passed = sum(r["verdict"] == "PASS" for r in rows)
    print(f"report: {argv[2]}/report.html: {len(rows)} boards, {passed} passed, "
          f"{len(rows) - passed} not")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
