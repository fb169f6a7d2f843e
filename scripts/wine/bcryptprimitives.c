/*
 * ProcessPrng, the one function of bcryptprimitives.dll that Rust's standard
 * library imports on Windows (its source of random bytes, e.g. for HashMap
 * keys). Windows 10 and later have the DLL; Wine 8 (Debian 12) does not, so
 * scripts/fmu-binaries.sh builds this stand-in next to harness.exe for the
 * Wine test. It takes the bytes from BCryptGenRandom, which Wine has.
 */
#include <windows.h>
#include <bcrypt.h>

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T size)
{
    while (size > 0) {
        ULONG chunk = size > 0x40000000 ? 0x40000000 : (ULONG)size;
        if (!BCRYPT_SUCCESS(BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG)))
            return FALSE;
        data += chunk;
        size -= chunk;
    }
    return TRUE;
}
