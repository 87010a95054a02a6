// simplex_common.glsl - exact float32 skewing onto the simplex lattice, shared by simplex2/3/4d.
// Input: an int sum of lattice coordinates and a skew factor F in 64-bit fixed point.
// Output: floor(F * s) as int and fract(F * s) as float (error ~6e-8 for any |s| < 2^31).
// Constants: F_n = (sqrt(n+1) - 1) / n as floor(F_n * 2^64) split in (high, low) 32-bit words,
// computed with exact integer square roots (app/noise/ref_simplex.py holds the float64 values).
//
// Why: skewing p + F * sum(p) in float32 loses |p| * 2^-24 in every cell-local offset (~1e-4 at
// |p| = 1e3, O(1) at 1e5). Splitting p = floor(p) + fract(p) (both exact) and skewing the
// integer part in fixed point keeps the local offsets at ~1e-7 for every |p| < 2^24.
#ifndef NOISE_SIMPLEX_COMMON_GLSL
#define NOISE_SIMPLEX_COMMON_GLSL

// Inputs are clamped to +-2^28: float32 has no fraction bits beyond 2^24 anyway, and the int
// sums of 4 clamped coordinates stay below 2^31 (no overflow, no undefined float->int casts).
#ifndef NOISE_MAX_COORD
#error "lib/noise/simplex_common.glsl: NOISE_MAX_COORD comes from noisefx.noise.params.MAX_COORD"
#endif

const uvec2 NOISE_F2_FIXED = uvec2(0x5db3d742u, 0xc265539du);   // (sqrt(3) - 1) / 2
const uvec2 NOISE_F3_FIXED = uvec2(0x55555555u, 0x55555555u);   // 1 / 3
const uvec2 NOISE_F4_FIXED = uvec2(0x4f1bbcdcu, 0xbfa53e0au);   // (sqrt(5) - 1) / 4
const float NOISE_F2 = 0.366025403784438647;   // float versions for the small fractional sums
const float NOISE_F3 = 0.333333333333333333;
const float NOISE_F4 = 0.309016994374947424;
const float NOISE_G2 = 0.211324865405187118;   // (3 - sqrt(3)) / 6: unskew factors
const float NOISE_G3 = 0.166666666666666667;   // 1 / 6
const float NOISE_G4 = 0.138196601125010515;   // (5 - sqrt(5)) / 20

// floor(f * s) and fract(f * s) for int s and f in [0, 1) given as 64-bit fixed point.
void noise_fixed_mul(in int s, in uvec2 f, out int whole, out float frac)
{
    // |s| * f as a 96-bit product; keep the integer word and the top 64 fraction bits
    uint a = uint(abs(s));                   // abs(INT_MIN) wraps to INT_MIN: uint is still 2^31
    uint h1, l1, h2, l2;
    umulExtended(a, f.x, h1, l1);            // a * f_hi = h1 * 2^32 + l1
    umulExtended(a, f.y, h2, l2);            // a * f_lo = h2 * 2^32 + l2
    uint mid = l1 + h2;                      // fraction bits 2^-1 .. 2^-32 (mod 1)
    uint w = h1 + (mid < l1 ? 1u : 0u);      // carry into the integer part
    float fr = float(mid) * (1.0 / 4294967296.0) + float(l2) * (1.0 / 18446744073709551616.0);
    // negative s: f * s = -(w + fr) = (-w - 1) + (1 - fr)
    if (s < 0 && fr > 0.0) {
        whole = -int(w) - 1;
        frac = 1.0 - fr;
    } else {
        whole = s < 0 ? -int(w) : int(w);
        frac = fr;
    }
}

#endif  // NOISE_SIMPLEX_COMMON_GLSL
