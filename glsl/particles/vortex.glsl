// particles/vortex.glsl - the particles' vortex field (paper section 5): the curl of a vector
//   potential of flow noise (Bridson, Hourihan & Nordenstam 2007), so divergence-free; its
//   eddies turn with the flow-noise clock (rotating gradients); near the occluders the potential
//   is ramped so the flow goes around the solids (no velocity through their surfaces).
// Input: p in simulation coordinates (metres from the pass's origin; lib/occluders.glsl's
//   uniforms are set relative to the same origin), dt_offset = seconds after the step's start.
// Output: vortex_velocity(p, dt_offset) in m/s; vec3(0) when compiled with VORTEX 0.
//   Far from solids its RMS speed is u_vortex_gain / VORTEX_GAIN per octave (the settings'
//   amplitude, halving per octave).
// Potential: octave k < u_noise_octaves (frequency f_k = u_vortex_frequency
//   u_noise_lacunarity^k per metre, amplitude a_k = u_vortex_gain noise_octave_weight(k) m/s,
//   the weights 2^-k: lib/noise/octaves.glsl's NoiseOctaves block): psi_c += (a_k / f_k)
//   flow3(x_k) with x_k = p f_k + u_noise_octave_frac[k], lattice shifted by
//   VORTEX_SHIFT[3k + c] and offset by u_noise_octave_cell[k] (the noise library's far-origin
//   split of origin f_k, app/noise/origin.py, bound by app/noise/bindings.py), time =
//   u_noise_time (flow clock at the step's start, wrapped to [0, 256) in float64 on the CPU)
//   + u_vortex_speed dt_offset. Jacobian from flow3_grad_at: 3 noise evaluations per octave.
// Solids (d_i = solid i's signed distance < d0 = u_vortex_ramp): with alpha_i =
//   ramp(d_i / d0), ramp(r) = 15/8 r - 10/8 r^3 + 3/8 r^5 (|r| < 1; sign(r) beyond), n_i = its
//   SDF gradient, psi' = A psi + sum_i beta_i n_i (n_i . psi), A = prod alpha_i,
//   beta_i = (1 - alpha_i) prod_{k != i} alpha_k - Bridson's psi' = alpha psi + (1 - alpha)
//   n (n . psi) wherever at most one solid is within d0, and smooth where several are (the
//   nearest solid's normal would jump on their medial surface: a sheet of infinite curl).
//   Built solid by solid: Q <- alpha_i Q + (1 - alpha_i) A n_i (n_i . psi), A <- alpha_i A,
//   with the analytic Jacobian of every term (the SDF's Hessian dn/dp included), so the curl
//   near solids is analytic too - no finite differences, the same 3 noise evaluations/octave.
//   Box and capsule distances are only C1 (Hessian jumps on the planes through a box's edges
//   and a capsule's segment ends): the tangential velocity may jump across those planes.
// Constants: VORTEX_SHIFT - arbitrary lattice shifts (octave 0's are curl3's), not multiples of
//   any hash period. Twin: app/effects/particles/twin/vortex.py (vortex_velocity).
#ifndef PARTICLES_VORTEX_GLSL
#define PARTICLES_VORTEX_GLSL

#include "lib/occluders.glsl"
#include "lib/noise/flow.glsl"

#ifndef VORTEX
#error "define VORTEX 0 or 1 (noisefx.effects.particles.vortex_program.vortex_defines)"
#endif

#if VORTEX
#ifndef VORTEX_MAX_OCTAVES
#error "particles/vortex.glsl: VORTEX_MAX_OCTAVES comes from vortex_defines (Python)"
#endif
#ifndef NOISE_ORIGIN
#error "particles/vortex.glsl: the octaves take the far-origin path (vortex_defines)"
#endif
#include "lib/noise/octaves.glsl"

uniform float u_vortex_speed;       // flow-noise clock seconds per second (u_noise_time: its
                                    // value at the step's start, [0, 256))
uniform float u_vortex_frequency;   // octave 0: lattice units per metre (1 / scale)
uniform float u_vortex_gain;        // octave 0: amplitude * VORTEX_GAIN, m/s
uniform float u_vortex_ramp;        // d0, metres (> 0)

const ivec3 VORTEX_SHIFT[3 * VORTEX_MAX_OCTAVES] = ivec3[3 * VORTEX_MAX_OCTAVES](
    ivec3(0, 0, 0), ivec3(137, 59, -211), ivec3(-83, 191, 47),
    ivec3(-1013, 419, 733), ivec3(577, -887, 1291), ivec3(311, 1163, -659),
    ivec3(-1427, -271, 983), ivec3(853, 1549, -1117), ivec3(1699, -523, -1861),
    ivec3(-1979, 1237, 389), ivec3(2113, -1619, 677), ivec3(-601, -2237, 1523));

// Bridson's ramp and its derivative: (ramp(r), ramp'(r)); ramp' = 15/8 (1 - r^2)^2.
vec2 vortex_ramp(in float r)
{
    if (abs(r) >= 1.0) return vec2(sign(r), 0.0);
    float r2 = r * r;
    return vec2(r * (1.875 - r2 * (1.25 - 0.375 * r2)), 1.875 * (1.0 - r2) * (1.0 - r2));
}

// Solid i at p whose local point is q: unit normal n (its SDF gradient, world axes) and its
// derivative H = dn/dp (the SDF's Hessian, symmetric). From the local offset v between q and
// the nearest point of the solid's core - sphere: its centre; capsule: its segment; box,
// outside: the box (inside: none, the face normal is constant) - n = v / |v| and
// H = (diag(along) - n n^T) / |v|, along = the axes along which v follows q.
void vortex_solid_normal(in int i, in vec3 q, out vec3 n, out mat3 H)
{
    vec4 k = u_occluder_params[i];
    int shape = u_occluder_shape[i];
    vec3 v = q;
    vec3 along = vec3(1.0);
    if (shape == OCCLUDER_BOX) {
        vec3 e = abs(q) - k.xyz;
        along = vec3(greaterThan(e, vec3(0.0)));
        v = max(e, 0.0) * sdf_sign(q);
    } else if (shape == OCCLUDER_CAPSULE) {
        v = sdf_segment_offset(q, k.x);
        along.x = abs(q.x) > k.x ? 1.0 : 0.0;
    }
    vec3 nl = occluder_local_grad(i, q);
    float len = length(v);
    mat3 hl = mat3(0.0);
    if (len > 0.0) {
        hl = (mat3(along.x, 0.0, 0.0, 0.0, along.y, 0.0, 0.0, 0.0, along.z)
              - outerProduct(nl, nl)) / len;
    }
    mat3 r = u_occluder_axes[i];
    n = r * nl;
    H = r * hl * transpose(r);
}

vec3 vortex_velocity(in vec3 p, in float dt_offset)
{
    float time = u_noise_time + u_vortex_speed * dt_offset;
    // potential psi (m^2/s) and its Jacobian: column c of D = grad psi_c (1/s)
    vec3 psi = vec3(0.0);
    mat3 D = mat3(0.0);
    float f = u_vortex_frequency;
    for (int k = 0; k < VORTEX_MAX_OCTAVES; ++k) {
        if (float(k) >= u_noise_octaves) break;
        float a = u_vortex_gain * noise_octave_weight(k);
        // the far origin: octave k's lattice cell inside the hash, its remainder added here
        NOISE_OCTAVE_BEGIN(k);
        vec3 x = p * f + NOISE_OCTAVE_OFFSET3(k);
        vec4 n0 = flow3_grad_at(x, time, VORTEX_SHIFT[3 * k]);
        vec4 n1 = flow3_grad_at(x, time, VORTEX_SHIFT[3 * k + 1]);
        vec4 n2 = flow3_grad_at(x, time, VORTEX_SHIFT[3 * k + 2]);
        psi += (a / f) * vec3(n0.x, n1.x, n2.x);
        D += a * mat3(n0.yzw, n1.yzw, n2.yzw);
        f *= u_noise_lacunarity;
    }
    // ramp near solids: Q = the ramped potential, DQ its Jacobian (columns = grad Q_c),
    // alpha = the product of the ramps so far, g_alpha its gradient
    vec3 Q = psi;
    mat3 DQ = D;
    float alpha = 1.0;
    vec3 g_alpha = vec3(0.0);
    for (int i = 0; i < MAX_OCCLUDERS; ++i) {
        if (i >= u_occluder_count) break;
        vec3 q = occluder_local(i, p);
        float d = occluder_local_sdf(i, q);
        if (d >= u_vortex_ramp) continue;
        vec3 n;
        mat3 H;
        vortex_solid_normal(i, q, n, H);
        vec2 ramp = vortex_ramp(d / u_vortex_ramp);
        vec3 g_ramp = (ramp.y / u_vortex_ramp) * n;          // grad alpha_i (grad d = n)
        // P = n (n . psi) and its Jacobian: s grad n_c + n_c grad s, grad s = H psi + D n
        float s = dot(n, psi);
        vec3 g_s = H * psi + D * n;
        vec3 P = s * n;
        mat3 DP = s * H + outerProduct(g_s, n);
        // Q <- alpha_i Q + w P, w = (1 - alpha_i) alpha
        float w = (1.0 - ramp.x) * alpha;
        vec3 g_w = (1.0 - ramp.x) * g_alpha - alpha * g_ramp;
        DQ = ramp.x * DQ + outerProduct(g_ramp, Q) + outerProduct(g_w, P) + w * DP;
        Q = ramp.x * Q + w * P;
        g_alpha = ramp.x * g_alpha + alpha * g_ramp;
        alpha *= ramp.x;
    }
    // curl Q = (dQz/dy - dQy/dz, dQx/dz - dQz/dx, dQy/dx - dQx/dy)
    return vec3(DQ[2].y - DQ[1].z, DQ[0].z - DQ[2].x, DQ[1].x - DQ[0].y);
}

#else
vec3 vortex_velocity(in vec3 p, in float dt_offset) { return vec3(0.0); }
#endif  // VORTEX

#endif  // PARTICLES_VORTEX_GLSL
