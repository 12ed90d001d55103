#!/usr/bin/env bash
# Cross-platform checks of the FMUs, called by scripts/test-all.sh.
#
#   bash scripts/cross-check.sh           # set up, build every platform, check
#   bash scripts/cross-check.sh --setup   # only install the cross toolchains
#   bash scripts/cross-check.sh --no-build   # check the FMUs already in target/fmu
#
# Setup (idempotent): Debian's MinGW-w64 (Windows linker), Wine (runs the Windows driver),
# qemu-user and the AArch64 glibc (runs the ARM driver), pkgconf; the Rust std of
# x86_64-pc-windows-gnu and aarch64-unknown-linux-gnu (rustup); zig from PyPI (`ziglang`
# in the project's venv), which links the Linux binaries against glibc 2.17.
#
# Checks: `cargo run --release -p fmu -- --all-platforms --no-run` puts linux64, win64 and
# aarch64-linux binaries into target/fmu/{DBTD,BitRock}.fmu and the C API archives into
# target/fmu/dist. For every binary: exported symbols are exactly the 34 fmi2 functions and
# the dbtd_* functions of include/dbtd.h; the Linux ones need no glibc symbol version above
# 2.17 and the Windows ones no DLL beyond the system's. tests/cross/driver.c, compiled for
# each platform (gcc, MinGW-w64 run under Wine, zig for AArch64 run under qemu-aarch64),
# loads both FMU binaries, instantiates both, runs 1 s of the baseline through DBTD and 10
# steps of BitRock, and must print what the same driver prints with the native library.
# The C API is installed with `--install` and examples/c/drill.c is built against it with
# pkg-config.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
venv="$root/.venv"
started=$(date +%s)
ZIGLANG_VERSION=0.17.1

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi
}

setup() {
  local need=() pkg t
  for pkg in gcc-mingw-w64-x86-64 wine64 qemu-user libc6-arm64-cross pkgconf binutils; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
  done
  if [ ${#need[@]} -gt 0 ]; then
    as_root apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}"
  fi
  for t in x86_64-pc-windows-gnu aarch64-unknown-linux-gnu; do
    rustup target list --installed | grep -qx "$t" || rustup target add "$t"
  done
  if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -c "import ziglang" 2>/dev/null \
    || "$venv/bin/python" -m pip install -q "ziglang==$ZIGLANG_VERSION"
}

setup
echo "cross-check: setup done in $(( $(date +%s) - started )) s"
[ "${1:-}" = "--setup" ] && exit 0

zig=$("$venv/bin/python" -c "import ziglang, os; print(os.path.join(os.path.dirname(ziglang.__file__), 'zig'))")
wine=$(command -v wine64 || echo /usr/lib/wine/wine64)

if [ "${1:-}" = "--no-build" ]; then
  packager=("$root/target/release/fmu")
else
  # The packager with the workspace's features (what scripts/test-all.sh built), so that
  # target/release is not rebuilt with other features; it builds the lean native library
  # in target/lean and every platform's in target/TRIPLE.
  cargo build --release --workspace --bin fmu -q
  packager=("$root/target/release/fmu")
  "${packager[@]}" --all-platforms --no-run
  echo "cross-check: builds done at $(( $(date +%s) - started )) s"
fi

work="$root/target/cross-check"
rm -rf "$work"
mkdir -p "$work"
for id in DBTD BitRock; do
  "$venv/bin/python" -m zipfile -e "target/fmu/$id.fmu" "$work/$id"
done
guid() { grep -o 'guid="[^"]*"' "$work/$1/modelDescription.xml" | head -1 | cut -d'"' -f2; }
g_dbtd=$(guid DBTD)
g_bitrock=$(guid BitRock)

fail() { echo "cross-check: FAILED: $*" >&2; exit 1; }

# The symbols every binary must export, and nothing else.
fmi2_functions="fmi2CancelStep fmi2CompletedIntegratorStep fmi2DeSerializeFMUstate fmi2DoStep
fmi2EnterContinuousTimeMode fmi2EnterEventMode fmi2EnterInitializationMode fmi2ExitInitializationMode
fmi2FreeFMUstate fmi2FreeInstance fmi2GetBoolean fmi2GetBooleanStatus fmi2GetContinuousStates
fmi2GetDerivatives fmi2GetDirectionalDerivative fmi2GetEventIndicators fmi2GetFMUstate fmi2GetInteger
fmi2GetIntegerStatus fmi2GetNominalsOfContinuousStates fmi2GetReal fmi2GetRealOutputDerivatives
fmi2GetRealStatus fmi2GetStatus fmi2GetString fmi2GetStringStatus fmi2GetTypesPlatform fmi2GetVersion
fmi2Instantiate fmi2NewDiscreteStates fmi2Reset fmi2SerializeFMUstate fmi2SerializedFMUstateSize
fmi2SetBoolean fmi2SetContinuousStates fmi2SetDebugLogging fmi2SetFMUstate fmi2SetInteger
fmi2SetReal fmi2SetRealInputDerivatives fmi2SetString fmi2SetTime fmi2SetupExperiment fmi2Terminate"
# Co-Simulation FMUs export the common and the CS functions (34); the Model Exchange ones
# must be absent.
me_only="fmi2CompletedIntegratorStep fmi2EnterContinuousTimeMode fmi2EnterEventMode
fmi2GetContinuousStates fmi2GetDerivatives fmi2GetEventIndicators fmi2GetNominalsOfContinuousStates
fmi2NewDiscreteStates fmi2SetContinuousStates fmi2SetTime"
expected=$( (for f in $fmi2_functions; do case " $(echo $me_only) " in *" $f "*) ;; *) echo "$f" ;; esac; done
  grep -oE '\bdbtd_[a-z0-9_]+\(' include/dbtd.h | tr -d '(' ) | sort -u)
[ "$(echo "$expected" | grep -c '^fmi2')" = 34 ] || fail "the expected list does not hold 34 fmi2 functions"

exports() {
  case "$1" in
    *.dll) x86_64-w64-mingw32-objdump -p "$1" | sed -n '/\[Ordinal\/Name Pointer\] Table/,/^$/p' \
             | awk 'NR > 1 && NF { print $NF }' | sort -u ;;
    *) nm -D --defined-only "$1" | awk '{ print $3 }' | sort -u ;;
  esac
}

check_binary() {
  local bin=$1 got max
  got=$(exports "$bin")
  if [ "$got" != "$expected" ]; then
    diff <(echo "$expected") <(echo "$got") >&2 || true
    fail "$bin exports differ from the 34 fmi2 functions + dbtd_* (< expected, > found)"
  fi
  case "$bin" in
    *.dll)
      local dll
      for dll in $(x86_64-w64-mingw32-objdump -p "$bin" | awk '/DLL Name:/ { print $3 }'); do
        case "$(echo "$dll" | tr 'A-Z' 'a-z')" in
          kernel32.dll | ntdll.dll | msvcrt.dll | userenv.dll | ws2_32.dll | bcryptprimitives.dll \
            | advapi32.dll | api-ms-win-*) ;;
          *) fail "$bin needs $dll, which is not a system DLL" ;;
        esac
      done ;;
    *)
      max=$(objdump -T "$bin" | grep -oE 'GLIBC_[0-9]+(\.[0-9]+)*' | sed 's/GLIBC_//' | sort -uV | tail -1)
      [ "$(printf '%s\n2.17\n' "$max" | sort -V | tail -1)" = 2.17 ] \
        || fail "$bin needs GLIBC_$max (more than 2.17)" ;;
  esac
  echo "cross-check: $bin: $(echo "$got" | grep -c '^fmi2') fmi2 + $(echo "$got" | grep -c '^dbtd_') dbtd_ exports ok"
}

# The driver for each platform, and its output against the native library's.
cc_flags=(-std=c99 -O2 -Wall -Wextra -Werror)
gcc "${cc_flags[@]}" tests/cross/driver.c -o "$work/driver" -ldl
x86_64-w64-mingw32-gcc "${cc_flags[@]}" -static tests/cross/driver.c -o "$work/driver.exe"
# Wine 8 lacks bcryptprimitives.dll (Windows 10 has it); a test-only stand-in beside the driver.
x86_64-w64-mingw32-gcc "${cc_flags[@]}" -shared tests/cross/wine_bcryptprimitives.c \
  -o "$work/bcryptprimitives.dll" -ladvapi32
"$zig" cc -target aarch64-linux-gnu.2.17 "${cc_flags[@]}" tests/cross/driver.c -o "$work/driver-aarch64" -ldl

mkdir -p "$work/native"
cp target/lean/release/libdbtd.so "$work/native/DBTD.so"
cp target/lean/release/libdbtd.so "$work/native/BitRock.so"
"$work/driver" "$work/native" so "$g_dbtd" "$g_bitrock" >"$work/native.txt"

compare() {
  # Same lines as the native run, numbers within 1e-9 relative plus 1e-9 absolute (SI units;
  # libm may differ by an ulp, and a force that is zero up to rounding has no relative scale).
  "$venv/bin/python" - "$work/native.txt" "$1" <<'PY'
import sys
a = [l.split() for l in open(sys.argv[1])]
b = [l.split() for l in open(sys.argv[2])]
assert len(a) == len(b) == 12, (len(a), len(b))
worst = 0.0
for (na, va), (nb, vb) in zip(a, b):
    assert na == nb, (na, nb)
    x, y = float(va), float(vb)
    d = abs(x - y)
    assert d <= 1e-9 * max(abs(x), abs(y)) + 1e-9, f"{na}: native {x!r}, {sys.argv[2]} {y!r}"
    if abs(x) > 1e-6:
        worst = max(worst, d / abs(x))
print(f"largest relative difference from native {worst:.3g} (values above 1e-6)")
PY
}

for plat in linux64 win64 aarch64-linux; do
  case $plat in win64) ext=dll ;; *) ext=so ;; esac
  dir="$work/bin/$plat"
  mkdir -p "$dir"
  for id in DBTD BitRock; do
    bin="$work/$id/binaries/$plat/$id.$ext"
    [ -f "$bin" ] || fail "$id.fmu has no binaries/$plat/$id.$ext"
    check_binary "$bin"
    cp "$bin" "$dir/"
  done
  out="$work/$plat.txt"
  case $plat in
    linux64) "$work/driver" "$dir" so "$g_dbtd" "$g_bitrock" >"$out" ;;
    win64) (cd "$work" && WINEPREFIX="$work/wine" WINEDEBUG=-all "$wine" driver.exe "bin/$plat" dll \
              "$g_dbtd" "$g_bitrock" | tr -d '\r' >"$out") ;;
    aarch64-linux) qemu-aarch64 -L /usr/aarch64-linux-gnu "$work/driver-aarch64" "$dir" so \
                     "$g_dbtd" "$g_bitrock" >"$out" ;;
  esac
  echo "cross-check: $plat driver: $(compare "$out")"
done

# The C API archives, and an install that a C program links with pkg-config.
for plat in linux64 win64 aarch64-linux; do
  a="target/fmu/dist/dbtd-0.1.0-$plat.zip"
  [ -f "$a" ] || fail "no $a"
  listing=$("$venv/bin/python" -m zipfile -l "$a")
  for f in include/dbtd.h lib/pkgconfig/dbtd.pc; do
    echo "$listing" | grep -q "$f" || fail "$a lacks $f"
  done
done
"${packager[@]}" --no-build --install "$work/prefix"
export PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig"
# shellcheck disable=SC2046
gcc -std=c99 -Wall -Werror examples/c/drill.c -o "$work/drill" $(pkg-config --cflags --libs dbtd) \
  -Wl,-rpath,"$work/prefix/lib"
"$work/drill" >/dev/null || fail "examples/c/drill.c against the installed library"
echo "cross-check: --install and pkg-config ok"
echo "cross-check: all platforms passed in $(( $(date +%s) - started )) s"
