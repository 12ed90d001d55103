/*
 * Test-only stand-in for Windows' bcryptprimitives.dll under Wine 8 (Debian 12), which lacks
 * it: Rust's standard library imports ProcessPrng from it (Windows 10 and later have it).
 * scripts/cross-check.sh builds this next to the Windows driver so that Wine can load the
 * FMU's DLL; it is never shipped. ProcessPrng fills the buffer with random bytes, here from
 * RtlGenRandom (advapi32's SystemFunction036).
 */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG n = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        length -= n;
    }
    return TRUE;
}
