#!/usr/bin/env python3
"""Runs the cases of docs/reproduction.md with the dbtd tool and writes its tables.

Usage: python3 scripts/reproduce.py [--duration 100] [--jobs 2] [--tool target/release/dbtd]
                                    [--write docs/reproduction.md]

Without --write the markdown goes to stdout; with it, the part of the file between the
markers `<!-- reproduce.py: begin -->` and `<!-- reproduce.py: end -->` is replaced.
Every number of that part comes from a `dbtd simulate` run made here.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

KEYS = ["stick_fraction", "ssi", "ssfi", "lvii", "f_torsional_hz", "f_axial_hz",
        "f_lateral_hz", "whirl", "max_lateral_mm", "mean_rop_m_per_h"]
SPEEDS = [30, 40, 50, 60, 70, 80, 100, 120, 240, 270]
DRILL_OFF_SPEEDS = [60, 120]
DRILL_OFF_WEIGHTS = [20, 30, 40, 50, 60, 70, 80, 90, 100]  # kN
BEGIN, END = "<!-- reproduce.py: begin -->", "<!-- reproduce.py: end -->"
# The three ways of bounding the lateral motion beyond the lateral cutting limit, each
# stated in full so that the comparison does not depend on the defaults.
BOUNDS = [
    ("inelastic collision zeta_p = 1", ["--lateral-stick", "off", "--set", "zeta_p=1"]),
    ("contact damping c_contact = 3e6", ["--lateral-stick", "off", "--set", "zeta_p=1",
                                         "--set", "c_contact=3e6"]),
    ("lateral sticking state", ["--lateral-stick", "on"]),
]
# Stuck at least this fraction of the window: stick-slip; less (but stuck): intermittent.
STICK_SLIP_MIN = 0.01


def run(tool, duration, args):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "s.json")
        subprocess.run([tool, "simulate", "-q", "--duration", str(duration), "--summary", out,
                        *args], capture_output=True, text=True)
        with open(out) as f:  # a failed run writes its summary with the error too
            return json.load(f)


def fmt(v):
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def table(title, rows):
    out = [f"### {title}\n", "| case | " + " | ".join(KEYS) + " |",
           "|" + "---|" * (len(KEYS) + 1)]
    for name, s in rows:
        if "error" in s:
            msg = s["error"].split(": the lateral")[0]
            out.append(f"| {name} | stopped at {s['stopped_at_s']:.1f} s: {msg} |"
                       + " |" * (len(KEYS) - 1))
        else:
            out.append(f"| {name} | " + " | ".join(fmt(s[k]) for k in KEYS) + " |")
    return "\n".join(out) + "\n"


def claims(r):
    """The paper's results beside this model's, the agreement judged from the numbers."""
    d = {rpm: r[("dbtd", rpm)] for rpm in SPEEDS}
    g = {rpm: r[("rgd", rpm)] for rpm in SPEEDS}
    pct = lambda s: f"{100 * s['stick_fraction']:.2g} %"
    rows = []
    a, b = d[40], g[40]
    rows.append((
        "40 r/min: stick-slip, one dominant axial and torsional frequency, 0.299 Hz "
        "(natural frequency 0.308 Hz)",
        f"DBTD: stuck {pct(a)} of the time, SSI {a['ssi']:.2f}, f_t {a['f_torsional_hz']:.3f} Hz, "
        f"f_a {a['f_axial_hz']:.3f} Hz; RGD: stuck {pct(b)}, SSI {b['ssi']:.2f}, "
        f"f_t {b['f_torsional_hz']:.3f} Hz",
        "yes" if a["stick_fraction"] > 0 and abs(a["f_torsional_hz"] - 0.299) < 0.03 else "no"))
    mid = [40, 50, 60, 70, 80, 100, 120]
    lower = [s for s in mid if d[s]["ssi"] < g[s]["ssi"]]
    rows.append((
        "torsional stick-slip of DBTD stronger than RGD's",
        "SSI DBTD / RGD: " + ", ".join(f"{d[s]['ssi']:.2f} / {g[s]['ssi']:.2f} ({s})" for s in mid),
        "yes" if not lower else "not at " + ", ".join(map(str, lower)) + " r/min"))
    rows.append((
        "70 r/min: intermittent stick-slip",
        "DBTD stuck " + ", ".join(f"{pct(d[s])} at {s}" for s in [60, 70, 80]),
        "yes" if 0 < d[70]["stick_fraction"] < d[40]["stick_fraction"] else "no"))
    rows.append((
        "120 r/min: no stick-slip",
        f"DBTD stuck {pct(d[120])}; SSI {d[120]['ssi']:.2f} (a torsional oscillation driven by "
        "the lateral contacts)",
        "yes" if d[120]["stick_fraction"] == 0 else "no"))
    last = lambda m: max([s for s in SPEEDS if m[s]["stick_fraction"] > 0], default=0)
    rows.append((
        "lateral cutting raises the speed needed to escape stick-slip, compared with RGD",
        f"last speed with stuck phases: {last(d)} r/min (DBTD), {last(g)} r/min (RGD)",
        "yes" if last(d) > last(g) else "no"))
    higher = [s for s in mid if d[s]["ssfi"] > g[s]["ssfi"]]
    rows.append((
        "lateral cutting reduces the amplitude stability (higher SSFI)",
        "SSFI DBTD / RGD: " + ", ".join(f"{d[s]['ssfi']:.2f} / {g[s]['ssfi']:.2f} ({s})"
                                        for s in mid),
        "yes" if len(higher) == len(mid) else
        ("only at " + ", ".join(map(str, higher)) + " r/min" if higher else "no")))
    whirls = {d[s]["whirl"] for s in SPEEDS}
    rows.append((
        "lateral motion backward, no forward whirl found",
        "whirl at 30-270 r/min: " + ", ".join(sorted(whirls)),
        "yes" if whirls == {"backward"} else "partly"))
    w = d[270]
    err = 100 * (w["f_lateral_hz"] - 1.35) / 1.35
    rows.append((
        "270 r/min: periodic backward whirl, lateral dominant frequency 1.35 Hz",
        f"whirl {w['whirl']}, {w['f_lateral_hz']:.2f} Hz, largest offset "
        f"{w['max_lateral_mm']:.1f} mm",
        f"whirl {'yes' if w['whirl'] == 'backward' else 'no'}, frequency {err:+.0f} %"))
    lv = [d[s]["lvii"] for s in SPEEDS]
    dips = [SPEEDS[i + 1] for i in range(len(lv) - 1) if lv[i + 1] < lv[i]]
    rows.append((
        "lateral vibration intensity (LVII) rises with speed",
        "LVII at " + ", ".join(f"{s}" for s in SPEEDS) + " r/min: "
        + ", ".join(f"{x:.1f}" for x in lv),
        "yes" if not dips else "yes, but for dips at " + ", ".join(map(str, dips)) + " r/min"))
    out = ["| paper (sections 3.2 and 4) | this model (defaults) | agreement |", "|---|---|---|"]
    out += [f"| {p} | {m} | {a} |" for p, m, a in rows]
    return "\n".join(out) + "\n"


def bounds(r, dur):
    """The regime map of each lateral bound: stick-slip and intermittent ranges, escape
    speed against RGD, whirl at 240 and 270 r/min, LVII over speed, time laterally stuck."""
    g = {rpm: r[("rgd", rpm)] for rpm in SPEEDS}
    last = lambda m: max([s for s in SPEEDS if "error" not in m[s]
                          and m[s]["stick_fraction"] > 0], default=0)
    speeds = lambda m, keep: ", ".join(str(s) for s in SPEEDS if "error" not in m[s]
                                       and keep(m[s]["stick_fraction"])) or "none"
    head = ["bound", "stick-slip (stuck >= 1 %) r/min", "intermittent (0-1 %) r/min",
            "last stuck r/min (RGD)", "runs away at r/min", "240 r/min whirl, f_lat Hz",
            "270 r/min whirl, f_lat Hz", "LVII 30..270 r/min", "laterally stuck % (40, 120)"]
    out = [f"### Three ways of bounding the lateral motion, DBTD, {dur:g} s\n",
           "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i, (name, _) in enumerate(BOUNDS):
        d = {rpm: r[("bound", i, rpm)] for rpm in SPEEDS}
        ok = lambda s: "error" not in d[s]
        whirl = lambda s: (f"{d[s]['whirl']}, {d[s]['f_lateral_hz']:.2f} "
                           f"({d[s]['whirl_rate_turns_per_s']:+.2f} turns/s)" if ok(s)
                           else f"runs away at {d[s]['stopped_at_s']:.0f} s")
        lv = ", ".join(f"{d[s]['lvii']:.1f}" if ok(s) else "-" for s in SPEEDS)
        lat = ", ".join(f"{100 * d[s]['lateral_stick_fraction']:.2g}" if ok(s) else "-"
                        for s in [40, 120])
        away = ", ".join(str(s) for s in SPEEDS if not ok(s)) or "none"
        out.append("| " + " | ".join([
            name, speeds(d, lambda f: f >= STICK_SLIP_MIN),
            speeds(d, lambda f: 0 < f < STICK_SLIP_MIN), f"{last(d)} ({last(g)})", away,
            whirl(240), whirl(270), lv, lat]) + " |")
    out.append("")
    out.append(table(f"The three bounds at each speed, DBTD, {dur:g} s",
                     [(f"{name}, {s} r/min", r[("bound", i, s)])
                      for i, (name, _) in enumerate(BOUNDS) for s in SPEEDS]))
    return "\n".join(out) + "\n"


def drill_off(r, dur):
    """The drill-off table: imposed WOB, mean WOB, ROP, penetration per revolution, MSE and
    stuck time per weight and speed."""
    cols = ["mean WOB kN", "ROP m/h", "mm/rev", "MSE MPa", "stuck %", "SSI", "settled"]
    head = "| W0 kN | " + " | ".join(f"{s} r/min: {c}" if i == 0 else c
                                    for s in DRILL_OFF_SPEEDS for i, c in enumerate(cols)) + " |"
    out = [f"### Drill-off, DBTD, imposed WOB (`--axial wob`), {dur:g} s, summary over the "
           "second half\n", head, "|" + "---|" * (1 + len(cols) * len(DRILL_OFF_SPEEDS))]
    for w in DRILL_OFF_WEIGHTS:
        cells = [str(w)]
        for rpm in DRILL_OFF_SPEEDS:
            s = r[("wob", rpm, w)]
            if "error" in s:
                cells += [f"stopped at {s['stopped_at_s']:.1f} s (lateral runaway)"
                          if "off the hole axis" in s["error"] else "failed"] + [""] * (len(cols) - 1)
            else:
                opt = lambda v: "-" if v is None else f"{v:.3g}"
                cells += [f"{s['mean_wob_kn']:.2f}", f"{s['mean_rop_m_per_h']:.3g}",
                          opt(s["mean_doc_mm_per_rev"]), opt(s["mse_mpa"]),
                          f"{100 * s['stick_fraction']:.2g}", f"{s['ssi']:.2f}",
                          "yes" if s["window_settled"] else "no"]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--tool", default="target/release/dbtd")
    ap.add_argument("--write", help="markdown file whose generated part to replace")
    a = ap.parse_args()
    t, dur = a.tool, a.duration

    cases = {}
    for rpm in SPEEDS:
        for model in ["rgd", "dbtd"]:
            cases[(model, rpm)] = ["--model", model, "--rpm", str(rpm)]
    for rpm in [40, 70, 120, 240, 270]:
        cases[("literal", rpm)] = ["--literal", "--rpm", str(rpm)]
    for rpm in [40, 120]:
        for z in [0.1, 0.3, 1, 3]:
            cases[("zeta_p", rpm, z)] = ["--rpm", str(rpm), "--set", f"zeta_p={z}"]
    for rpm in [40, 120, 270]:
        for c in [1e6, 3e6]:
            cases[("c_contact", rpm, c)] = ["--rpm", str(rpm), "--set", f"c_contact={c}"]
    for i, (_, args) in enumerate(BOUNDS):
        for rpm in SPEEDS:
            cases[("bound", i, rpm)] = ["--rpm", str(rpm), *args]
    for rpm in DRILL_OFF_SPEEDS:
        for w in DRILL_OFF_WEIGHTS:
            cases[("wob", rpm, w)] = ["--axial", "wob", "--rpm", str(rpm), "--wob", str(w * 1000)]
    with ThreadPoolExecutor(a.jobs) as pool:
        futures = {k: pool.submit(run, t, dur, args) for k, args in cases.items()}
        r = {k: f.result() for k, f in futures.items()}

    parts = [
        f"Generated by `python3 scripts/reproduce.py --duration {dur:g} --write "
        "docs/reproduction.md` (18 m/h, 50 kN, Appendix B parameters, steady start, 0.1 mm "
        f"initial offset, start kick omega_kick = 0.05 rad/s, {dur:g} s, indices over the "
        "second half of the run from every internal step).\n",
        "## The paper's results beside this model's\n",
        claims(r),
        table(f"Speed sweep, DBTD (defaults: zeta_p = 1, c_contact = 0) and RGD, {dur:g} s",
              [(f"{m} {s} r/min", r[(m, s)]) for s in SPEEDS for m in ["rgd", "dbtd"]]),
        table(f"Literal equations (elastic collision zeta_p = 0, c_contact = 0), {dur:g} s",
              [(f"literal {s} r/min", r[("literal", s)]) for s in [40, 70, 120, 240, 270]]),
        table(f"Collision damping ratio at 40 and 120 r/min, {dur:g} s",
              [(f"{s} r/min, zeta_p = {z:g}", r[("zeta_p", s, z)])
               for s in [40, 120] for z in [0.1, 0.3, 1, 3]]),
        table(f"With lateral contact damping as well (zeta_p = 1), {dur:g} s",
              [(f"{s} r/min, c_contact = {c:g}", r[("c_contact", s, c)])
               for s in [40, 120, 270] for c in [1e6, 3e6]]),
        bounds(r, dur),
        drill_off(r, dur),
    ]
    text = "\n".join(parts)
    if not a.write:
        print(text)
        return
    with open(a.write) as f:
        doc = f.read()
    if BEGIN not in doc or END not in doc:
        sys.exit(f"reproduce.py: {a.write} has no {BEGIN} ... {END} markers")
    doc = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END),
                 lambda _: f"{BEGIN}\n{text}\n{END}", doc, flags=re.S)
    with open(a.write, "w") as f:
        f.write(doc)


if __name__ == "__main__":
    main()
