#!/usr/bin/env python3
"""The parameter sweep of `dbtd sweep`, run through DBTD.fmu on Dask.

    python scripts/dask_sweep.py --rpm 40:60:20 --model dbtd,rgd --duration 10 --out map.csv
    python scripts/dask_sweep.py ... --scheduler tcp://host:8786      # a running cluster

Same command-line shape, same cases (the cartesian product of the axes, first axis
slowest), same CSV columns and cell formats, same JSON beside the CSV, same resume rule as
the native sweep (`src/sweep.rs`). Each case is one Dask task that runs the FMU with fmpy's
FMU2Slave at communication steps of one internal step (0.2 ms), records the summary window
(the second half of the run) as `dbtd::run::simulate` does, with running statistics over
every step, 10 ms means for the torsional spectrum and 1 ms samples for the axial and
lateral spectra, and computes the indices
with the C API's index functions (`dbtd_dominant_frequency`, `dbtd_stick_slip_indices`,
`dbtd_lvii`, `dbtd_whirl`) of the library inside the FMU, so that the summary equals the
native one. Parameters come from the same library: `dbtd_params_default`, then each
`--set`, then the case's axes (`dbtd_params_set`), validated by `dbtd_params_validate`,
and every FMU parameter is set explicitly from them (the FMU's start values are not
relied on).

The FMU is read once by the driver and broadcast to the workers, which extract it once per
worker process, so workers need fmpy but no shared file system.
"""

import argparse
import atexit
import ctypes
import hashlib
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from decimal import Decimal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_FMU = os.path.join(ROOT, "target", "fmu", "DBTD.fmu")

# As in src/model/params.rs: RPM = pi / 30, M_PER_H = 1 / 3600 (values are multiplied).
RPM = math.pi / 30.0
M_PER_H = 1.0 / 3600.0
TAU = 2.0 * math.pi

SUMMARY_COLUMNS = [
    "mean_rop_m_per_h", "mean_rpm", "steady_depth_mm", "mean_depth_mm", "stick_fraction",
    "ssi", "ssfi", "ssfi_printed", "lvii", "contact_events", "f_torsional_hz", "f_axial_hz",
    "f_lateral_hz", "whirl", "whirl_turns", "max_lateral_mm", "wall_seconds", "steps",
]
INTEGER_COLUMNS = {"contact_events", "steps"}
# Columns written as JSON integers (src/sweep.rs `integer_column`): the counts and the
# integer and switch parameters.
JSON_INTEGER_COLUMNS = INTEGER_COLUMNS | {"n_blades", "regen_order", "angular_nodes", "model",
                                          "lateral_cutting", "start", "axial_drive"}
WHIRL = {0: "none", 1: "forward", 2: "backward", 3: "mixed"}
# Parameters of the core that the FMU takes as inputs.
INPUT_PARAMS = ("omega0", "v0", "w0")


# ---------------------------------------------------------------------------------------
# Number formats of the Rust side.

def _digits(x):
    """Shortest round-trip digits and exponent of a finite, non-zero |x|: x = 0.d1d2... * 10^kk."""
    sign, digits, exp = Decimal(repr(abs(x))).as_tuple()
    ds = "".join(map(str, digits)).rstrip("0") or "0"
    # Decimal value = int(all digits) * 10^exp; kk = position of the decimal point.
    kk = len(digits) + exp
    lead = len(ds) - len(ds.lstrip("0"))
    return ds.lstrip("0"), kk - lead


def rust_display(x):
    """Rust's `format!("{x}")` of an f64: shortest round-trip digits, never an exponent."""
    x = float(x)
    if x == 0.0:
        return "-0" if math.copysign(1.0, x) < 0 else "0"
    ds, kk = _digits(x)
    sign = "-" if x < 0 else ""
    if kk <= 0:
        return sign + "0." + "0" * (-kk) + ds
    if kk >= len(ds):
        return sign + ds + "0" * (kk - len(ds))
    return sign + ds[:kk] + "." + ds[kk:]


def json_number(x):
    """serde_json's (ryu's) text of an f64; `null` for NaN and infinities."""
    x = float(x)
    if not math.isfinite(x):
        return "null"
    if x == 0.0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    ds, kk = _digits(x)
    sign = "-" if x < 0 else ""
    n = len(ds)
    k = kk - n
    if 0 <= k and kk <= 16:
        return sign + ds + "0" * k + ".0"
    if 0 < kk <= 16:
        return sign + ds[:kk] + "." + ds[kk:]
    if -5 < kk <= 0:
        return sign + "0." + "0" * (-kk) + ds
    if n == 1:
        return f"{sign}{ds}e{kk - 1}"
    return f"{sign}{ds[0]}.{ds[1:]}e{kk - 1}"


# ---------------------------------------------------------------------------------------
# Axes, as src/sweep.rs parses them.

def parse_values(name, text):
    """`A:B:STEP` (B included when reached within a millionth of a step) or `a,b,c`."""
    if name == "model":
        out = []
        for m in text.split(","):
            m = m.strip()
            if m not in ("dbtd", "rgd"):
                raise ValueError(f"--model {m!r}: expected dbtd or rgd")
            out.append(0.0 if m == "dbtd" else 1.0)
        return out

    def num(s):
        try:
            v = float(s.strip())
        except ValueError:
            raise ValueError(f"{name}: {s!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{name}: {s} is not finite")
        return v

    parts = text.split(":")
    if len(parts) == 1:
        return [num(s) for s in text.split(",")]
    if len(parts) == 3:
        a, b, step = (num(p) for p in parts)
        if step <= 0.0 or b < a:
            raise ValueError(f"{name}: range {text} needs A <= B and STEP > 0")
        n = math.floor((b - a) / step + 1e-6)
        if n > 1_000_000:
            raise ValueError(f"{name}: range {text} has too many values")
        return [a + i * step for i in range(n + 1)]
    raise ValueError(f"{name}: {text!r} is neither A:B:STEP nor a list a,b,c")


def cell(name, value):
    if name == "model":
        return "rgd" if value == 1.0 else "dbtd"
    return rust_display(value)


def all_cases(axes):
    out = [[]]
    for _, values in axes:
        out = [prefix + [v] for prefix in out for v in values]
    return out


# ---------------------------------------------------------------------------------------
# The C API of the library inside the FMU.

PARAMS_BYTES = 2048  # larger than dbtd_params: the library fills only the fields it knows


class StickSlip(ctypes.Structure):
    _fields_ = [("struct_size", ctypes.c_size_t), ("cycles", ctypes.c_uint64),
                ("ssi", ctypes.c_double), ("ssfi", ctypes.c_double),
                ("ssfi_printed", ctypes.c_double)]


class CApi:
    def __init__(self, path):
        lib = self.lib = ctypes.CDLL(path)
        dp = ctypes.POINTER(ctypes.c_double)
        for name, args in {
            "dbtd_params_default": [ctypes.c_void_p],
            "dbtd_params_validate": [ctypes.c_void_p],
            "dbtd_params_set": [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double],
            "dbtd_params_get": [ctypes.c_void_p, ctypes.c_char_p, dp],
            "dbtd_dominant_frequency": [dp, ctypes.c_size_t, ctypes.c_double, dp],
            "dbtd_stick_slip_indices": [dp, ctypes.c_size_t, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_double, ctypes.POINTER(StickSlip)],
            "dbtd_lvii": [ctypes.c_uint64, ctypes.c_double, ctypes.c_double, dp],
            "dbtd_whirl": [dp, dp, ctypes.c_size_t, ctypes.c_double,
                           ctypes.POINTER(ctypes.c_uint32), dp],
        }.items():
            f = getattr(lib, name)
            f.argtypes = args
            f.restype = ctypes.c_int32
        lib.dbtd_last_error_message.restype = ctypes.c_char_p
        lib.dbtd_last_error_message.argtypes = []

    def check(self, status):
        if status != 0:
            raise ValueError(self.lib.dbtd_last_error_message().decode("utf-8", "replace"))

    def default_params(self):
        buf = ctypes.create_string_buffer(PARAMS_BYTES)
        ctypes.c_size_t.from_buffer(buf).value = PARAMS_BYTES
        self.check(self.lib.dbtd_params_default(buf))
        return buf

    def copy_params(self, p):
        buf = ctypes.create_string_buffer(PARAMS_BYTES)
        ctypes.memmove(buf, p, PARAMS_BYTES)
        return buf

    def set(self, p, name, value):
        self.check(self.lib.dbtd_params_set(p, name.encode(), float(value)))

    def get(self, p, name):
        v = ctypes.c_double()
        self.check(self.lib.dbtd_params_get(p, name.encode(), ctypes.byref(v)))
        return v.value

    def validate(self, p):
        self.check(self.lib.dbtd_params_validate(p))

    @staticmethod
    def _arr(values):
        return (ctypes.c_double * max(len(values), 1))(*values)

    def dominant_frequency(self, signal, dt):
        f = ctypes.c_double()
        if len(signal) < 4 or not (dt > 0.0):  # the core's answer for these
            return 0.0
        self.check(self.lib.dbtd_dominant_frequency(self._arr(signal), len(signal), dt,
                                                    ctypes.byref(f)))
        return f.value

    def stick_slip(self, omega, dt, f, omega0):
        r = StickSlip(struct_size=ctypes.sizeof(StickSlip))
        # The core's Cycles: no frequency or no samples = no cycles, all indices 0; SSI is
        # 0 for omega0 = 0 (the C API refuses these arguments instead).
        if not (f > 0.0) or not omega:
            return r
        if omega0 == 0.0:
            self.check(self.lib.dbtd_stick_slip_indices(self._arr(omega), len(omega), dt, f,
                                                        1.0, ctypes.byref(r)))
            r.ssi = 0.0
            return r
        self.check(self.lib.dbtd_stick_slip_indices(self._arr(omega), len(omega), dt, f,
                                                    omega0, ctypes.byref(r)))
        return r

    def lvii(self, events, window, f):
        v = ctypes.c_double()
        if not (window > 0.0 and f > 0.0):  # the core's lvii gives 0 here
            return 0.0
        self.check(self.lib.dbtd_lvii(events, window, f, ctypes.byref(v)))
        return v.value

    def whirl(self, x, y, rotation):
        d, turns = ctypes.c_uint32(), ctypes.c_double()
        self.check(self.lib.dbtd_whirl(self._arr(x), self._arr(y), len(x), rotation or 1.0,
                                       ctypes.byref(d), ctypes.byref(turns)))
        return (WHIRL[d.value] if rotation != 0.0 else "none"), turns.value


# ---------------------------------------------------------------------------------------
# One FMU per process, extracted once.

_FMU_CACHE = {}
FMU_TMP_ENV = "DBTD_FMU_TMPDIR"
_LOCK = threading.Lock()


class Fmu:
    def __init__(self, data):
        from fmpy import extract, read_model_description
        digest = hashlib.sha256(data).hexdigest()[:16]
        # Under the driver's folder when it made one (removed at its end), and removed at
        # this process's exit either way.
        d = tempfile.mkdtemp(prefix=f"dbtd-fmu-{digest}-",
                             dir=os.environ.get(FMU_TMP_ENV) or None)
        atexit.register(shutil.rmtree, d, True)
        archive = os.path.join(d, "DBTD.fmu")
        with open(archive, "wb") as f:
            f.write(data)
        self.md = read_model_description(archive)
        self.dir = extract(archive, os.path.join(d, "x"))
        self.ident = self.md.coSimulation.modelIdentifier
        self.capi = CApi(os.path.join(self.dir, "binaries", "linux64", self.ident + ".so"))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.params = [v for v in self.md.modelVariables if v.causality == "parameter"]
        self.count = 0


def fmu_for(data):
    key = hashlib.sha256(data).hexdigest()
    with _LOCK:
        if key not in _FMU_CACHE:
            _FMU_CACHE[key] = Fmu(data)
        return _FMU_CACHE[key]


def _logger(messages):
    from fmpy.fmi2 import fmi2CallbackLoggerTYPE

    # The FMU logs with the format "%s" and one string argument: take it as a sixth
    # argument (the x86-64 and AArch64 calling conventions pass it like a fixed one).
    proto = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                             ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p)

    def log(env, name, status, category, fmt, arg):
        text = arg if fmt == b"%s" and arg else fmt
        messages.append((status, (text or b"").decode("utf-8", "replace")))

    keep = proto(log)
    return keep, ctypes.cast(keep, fmi2CallbackLoggerTYPE)


def run_case(fmu_data, sets, names, case, duration):
    """Runs one case through the FMU; returns (summary dict or None, error or None)."""
    started = time.perf_counter()
    fmu = fmu_for(fmu_data)
    api = fmu.capi
    # Parameters: defaults, each --set, the case's axes, validation (as src/sweep.rs).
    try:
        p = api.default_params()
        for n, v in sets:
            api.set(p, n, v)
        for n, v in zip(names, case):
            if n == "rpm":
                api.set(p, "omega0", v * RPM)
            elif n == "rop":
                api.set(p, "v0", v * M_PER_H)
            elif n == "wob":
                api.set(p, "w0", v)
            else:
                api.set(p, n, v)
        api.validate(p)
        if not (math.isfinite(duration) and duration > 0.0):
            raise ValueError(f"duration {duration} s must be finite and positive")
    except ValueError as e:
        return None, str(e)
    par = {v.name: api.get(p, v.name) for v in fmu.params}
    for n in INPUT_PARAMS:
        par[n] = api.get(p, n)
    dt = par["dt"]
    omega0 = par["omega0"]

    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackFreeMemoryTYPE)
    from fmpy import calloc, free
    messages = []
    keep, logger = _logger(messages)
    cb = fmi2CallbackFunctions()
    cb.logger = logger
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    fmu.count += 1
    slave = FMU2Slave(guid=fmu.md.guid, unzipDirectory=fmu.dir, modelIdentifier=fmu.ident,
                      instanceName=f"case{fmu.count}")
    vr = {n: v.valueReference for n, v in fmu.vars.items()}
    try:
        slave.instantiate(callbacks=cb, loggingOn=False)
    except Exception as e:
        return None, f"fmi2Instantiate: {e}"
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        reals, ints, bools = ([], []), ([], []), ([], [])
        for v in fmu.params:
            target = {"Real": reals, "Integer": ints, "Boolean": bools}[v.type]
            target[0].append(v.valueReference)
            target[1].append(par[v.name])
        slave.setReal(reals[0], reals[1])
        slave.setInteger(ints[0], [int(x) for x in ints[1]])
        slave.setBoolean(bools[0], [x != 0.0 for x in bools[1]])
        slave.setReal([vr[n] for n in INPUT_PARAMS], [par[n] for n in INPUT_PARAMS])
        slave.exitInitializationMode()

        # As dbtd::run::simulate with RunConfig::new(duration): every internal step.
        window_start = 0.5 * duration
        tol = 1e-6 * dt
        every = max(int(round(1e-3 / dt)), 1)
        per_block = max(int(round(0.01 / dt)), 1)
        total = int(round(duration / dt))
        sdt = every * dt
        h = dt
        obs = [vr[n] for n in ("z", "theta", "omega", "x", "y", "d_a[1]")]
        obs_s = [vr[n] for n in ("vz", "vx")]
        ev = [vr["contact_events"]]
        getReal, getInteger, doStep = slave.getReal, slave.getInteger, slave.doStep
        omega_w, x_w, y_w, means, vz_s, vx_s = [], [], [], [], [], []
        z0 = theta0 = None
        events0 = None
        t0 = None
        stuck = 0
        depth = 0.0
        r2 = 0.0
        block_sum, in_block = 0.0, 0
        for i in range(total + 1):
            if i > 0:
                doStep(currentCommunicationPoint=(i - 1) * dt, communicationStepSize=h)
            if i * dt + tol >= window_start:
                z, th, om, x, y, da = getReal(obs)
                if t0 is None:
                    t0, z0, theta0 = i * dt, z, th
                    events0 = getInteger(ev)[0]
                omega_w.append(om)
                x_w.append(x)
                y_w.append(y)
                stuck += om == 0.0
                depth += max(da, 0.0)
                r2 = max(r2, x * x + y * y)
                block_sum += om
                in_block += 1
                if in_block == per_block:
                    means.append(block_sum / in_block)
                    block_sum, in_block = 0.0, 0
                if i % every == 0:
                    vz, vx = getReal(obs_s)
                    vz_s.append(vz)
                    vx_s.append(vx)
        z_end, th_end = getReal([vr["z"], vr["theta"]])
        events_end = getInteger(ev)[0]
        t_end = total * dt
        if t0 is None:
            t0, z0, theta0, events0 = t_end, z_end, th_end, events_end
    except Exception as e:
        errs = [m for s, m in messages if s >= 2]
        return None, (errs[-1] if errs else str(e))
    finally:
        try:
            slave.terminate()
        except Exception:
            pass
        try:
            slave.freeInstance()
        except Exception:
            pass
        del keep

    window = t_end - t0

    def mean(v):
        return v / window if window > 0.0 else 0.0

    f_t = api.dominant_frequency(means, per_block * dt)
    ss = api.stick_slip(omega_w, dt, f_t, omega0)
    events = events_end - events0
    whirl, turns = api.whirl(x_w, y_w, omega0)
    max_lat = math.sqrt(r2)
    nb = par["n_blades"]
    if omega0 <= 0.0:
        steady = 0.0
    else:
        steady = TAU * par["v0"] / (nb * omega0)
    summary = {
        "mean_rop_m_per_h": mean(z_end - z0) / M_PER_H,
        "mean_rpm": mean(th_end - theta0) / RPM,
        "steady_depth_mm": steady * 1e3,
        "mean_depth_mm": depth / max(len(omega_w), 1) * 1e3,
        "stick_fraction": stuck / max(len(omega_w), 1),
        "ssi": ss.ssi,
        "ssfi": ss.ssfi,
        "ssfi_printed": ss.ssfi_printed,
        "lvii": api.lvii(events, window, f_t),
        "contact_events": events,
        "f_torsional_hz": f_t,
        "f_axial_hz": api.dominant_frequency(vz_s, sdt),
        "f_lateral_hz": api.dominant_frequency(vx_s, sdt),
        "whirl": whirl,
        "whirl_turns": turns,
        "max_lateral_mm": max_lat * 1e3,
        "wall_seconds": time.perf_counter() - started,
        "steps": total,
    }
    return summary, None


def format_row(names, case, summary, error):
    inputs = ",".join(cell(n, v) for n, v in zip(names, case))
    if error is None:
        cells = []
        for k in SUMMARY_COLUMNS:
            v = summary[k]
            if k == "whirl":
                cells.append(v)
            elif k in INTEGER_COLUMNS:
                cells.append(str(int(v)))
            else:
                cells.append(json_number(v))
        return f"{inputs},{','.join(cells)},"
    empty = "," * (len(SUMMARY_COLUMNS) - 1)
    return f'{inputs},{empty},"{error.replace(chr(34), chr(39))}"'


def sort_table(csv_path, inputs):
    """Sorts the rows by their first `inputs` cells, as src/sweep.rs does when a sweep ends
    (numbers by value, models by name, the first column slowest)."""
    with open(csv_path) as f:
        lines = f.read().splitlines()
    if not lines:
        return

    def key(line):
        out = []
        for c in line.split(",")[:inputs]:
            try:
                out.append((0, float(c), c))
            except ValueError:
                out.append((1, 0.0, c))
        return out

    rows = sorted((l for l in lines[1:] if l.strip()), key=key)
    tmp = csv_path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join([lines[0], *rows]) + "\n")
    os.replace(tmp, csv_path)


def write_json(csv_path, json_path):
    """The CSV's rows as a JSON array of objects, as src/sweep.rs writes it (keys sorted,
    numbers as numbers, empty cells null)."""
    with open(csv_path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",") if lines else []

    def s(text):
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

    rows = []
    for line in lines[1:]:
        if not line.strip():
            continue
        i = line.find(',"')
        if i >= 0:
            cells, error = line[:i], line[i + 2:].rstrip('"')
        else:
            cells, error = line, None
        obj = {}
        for h, c in zip(header, cells.split(",")):
            if h == "error":
                continue
            try:
                x = float(c) if c.strip() == c and "_" not in c else float("nan")
            except ValueError:
                x = float("nan")
            if math.isfinite(x) and h in JSON_INTEGER_COLUMNS and c.lstrip("-").isdigit():
                obj[h] = c.lstrip("+")
            elif math.isfinite(x):
                obj[h] = json_number(x)
            elif c == "":
                obj[h] = "null"
            else:
                obj[h] = s(c)
        obj["error"] = "null" if error is None else s(error)
        body = ",\n".join(f"    {s(k)}: {obj[k]}" for k in sorted(obj))
        rows.append("  {\n" + body + "\n  }")
    text = "[\n" + ",\n".join(rows) + "\n]" if rows else "[]"
    with open(json_path, "w") as f:
        f.write(text + "\n")


# ---------------------------------------------------------------------------------------
# The driver.

def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rpm", help="top-drive speeds, r/min: A:B:STEP or a,b,c")
    ap.add_argument("--wob", help="weights on bit W0, N")
    ap.add_argument("--rop", help="hook speeds, m/h")
    ap.add_argument("--model", help="dbtd,rgd")
    ap.add_argument("--vary", action="append", default=[], metavar="NAME=A:B:STEP|a,b,c",
                    help="sweep any parameter (repeatable)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="set a parameter for every case (repeatable)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per case")
    ap.add_argument("--out", default="sweep.csv", help="CSV table (JSON written beside it)")
    ap.add_argument("--fmu", default=DEFAULT_FMU, help="DBTD.fmu (default target/fmu/DBTD.fmu)")
    ap.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://host:8786 "
                    "(default: a LocalCluster of --workers processes on this machine)")
    ap.add_argument("--workers", type=int, default=2, help="local workers (default 2)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    # The axes in the native order: model, rpm, rop, wob, then each --vary as given.
    axes_text = [(n, getattr(args, n)) for n in ("model", "rpm", "rop", "wob")
                 if getattr(args, n) is not None]
    for item in args.vary:
        if "=" not in item:
            ap.error(f"--vary {item!r}: expected NAME=VALUES")
        n, v = item.split("=", 1)
        axes_text.append((n.strip(), v))
    return args, axes_text


def main(argv=None):
    """Runs the sweep with the FMUs extracted under one temporary folder (the driver's and
    the local workers'), removed at the end."""
    parent = tempfile.mkdtemp(prefix="dbtd-fmu-sweep-")
    os.environ[FMU_TMP_ENV] = parent
    try:
        _main(argv)
    finally:
        shutil.rmtree(parent, ignore_errors=True)


def _main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    args, axes_text = parse_args(argv)
    if not axes_text:
        sys.exit("dask_sweep: nothing to sweep: give --rpm, --wob, --rop, --model or --vary")
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        sys.exit(f"dask_sweep: --duration {args.duration} must be a positive number of seconds")
    with open(args.fmu, "rb") as f:
        fmu_data = f.read()
    local = fmu_for(fmu_data)  # the driver checks names with the same library
    api = local.capi
    try:
        sets = []
        base = api.default_params()
        for item in args.set:
            if "=" not in item:
                raise ValueError(f"--set {item!r}: expected NAME=VALUE")
            n, v = item.split("=", 1)
            try:
                value = float(v)
            except ValueError:
                raise ValueError(f"--set {item!r}: {v!r} is not a number") from None
            api.set(base, n.strip(), value)
            sets.append((n.strip(), value))
        axes = []
        for n, text in axes_text:
            if n not in ("model", "rpm", "rop", "wob"):
                api.get(base, n)  # unknown names are refused here
            axes.append((n, parse_values(n, text)))
    except ValueError as e:
        sys.exit(f"dask_sweep: {e}")
    names = [n for n, _ in axes]
    header_line = ",".join(names + SUMMARY_COLUMNS + ["error"])
    out = args.out
    json_path = os.path.splitext(out)[0] + ".json"

    done = set()
    existing = None
    if os.path.exists(out):
        with open(out) as f:
            existing = f.read()
        lines = existing.splitlines()
        if lines and lines[0] != header_line:
            sys.exit(f"dask_sweep: {out} exists with other columns; choose another --out")
        for line in lines[1:]:
            if line.strip():
                done.add(",".join(line.split(",")[:len(names)]))
    cases = all_cases(axes)
    todo = [c for c in cases if ",".join(cell(n, v) for n, v in zip(names, c)) not in done]

    from dask.distributed import Client, LocalCluster, as_completed
    started = time.perf_counter()
    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, host="127.0.0.1")
        client = Client(cluster)
    failed = 0
    try:
        with open(out, "a") as csv:
            if not existing:
                csv.write(header_line + "\n")
                csv.flush()
            if todo:
                client.upload_file(os.path.abspath(__file__))
                data = client.scatter(fmu_data, broadcast=True)
                futures = {client.submit(run_case, data, sets, names, c, args.duration,
                                         pure=False): c for c in todo}
                for n, fut in enumerate(as_completed(futures), 1):
                    case = futures[fut]
                    try:
                        summary, error = fut.result()
                    except Exception as e:  # a worker died or the task could not run
                        summary, error = None, f"task failed: {type(e).__name__}: {e}"
                    if error is not None:
                        failed += 1
                    csv.write(format_row(names, case, summary, error) + "\n")
                    csv.flush()
                    if not args.quiet:
                        what = " ".join(f"{k}={cell(k, v)}" for k, v in zip(names, case))
                        state = "failed: " + error if error else "ok"
                        print(f"[{n}/{len(todo)}] {what}: {state}", file=sys.stderr, flush=True)
        sort_table(out, len(names))
        write_json(out, json_path)
        nw = len(client.scheduler_info().get("workers", {}))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"dask_sweep: {len(todo)} cases run ({failed} failed), {len(cases) - len(todo)} "
          f"already in {out}, {time.perf_counter() - started:.1f} s on {nw} workers; "
          f"JSON in {json_path}", file=sys.stderr)


if __name__ == "__main__":
    # Run the module under its own name so that tasks refer to `dask_sweep.run_case`, which
    # the workers import from the copy that `Client.upload_file` sends them.
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import dask_sweep

    dask_sweep.main()
