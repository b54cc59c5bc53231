/* TEST-ONLY stand-in for bcryptprimitives.dll, used by scripts/build_unity_plugins.sh --wine and never
 * shipped. The Rust standard library (1.78+) takes its randomness from ProcessPrng in
 * bcryptprimitives.dll, which Windows 10 and later have but Wine 8.0 (Debian 12) does not, so
 * envlight.dll cannot load there. This DLL exports ProcessPrng on top of bcrypt's
 * BCryptGenRandom (which Wine has), only so the C harness can run against envlight.dll under Wine. */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG) != 0) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
