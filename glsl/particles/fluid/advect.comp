#version 430 core
// particles/fluid/advect.comp - transport and forces, one texel (three faces and a cell) per
// invocation. Velocity: semi-Lagrangian advection (Stam 1999): each face traces back one
// explicit Euler step, x - dt u(x), and takes the trilinear value found there (clamped:
// constant beyond an array's ends), times u_decay = exp(-dissipation dt); plus buoyancy
// clamp(buoyancy dt (T - ambient)) on y-faces, T the mean of the two cells beside the face at
// the start of the step (the cell below at the open top); then the sources' pushes; then each
// component clamped to +-max_speed; fixed faces 0. Temperature: the same back-trace from the
// cell centre, relaxed to ambient by u_cool = exp(-cooling dt), then the sources; ambient in
// solid cells. Source s (a ball) moves a value inside it towards its own by w = 1 - exp(-rate
// dt (1 - d^2/r^2)^2): temperature always, a velocity component where the source's is
// non-zero and the flow is slower in its direction (a push, never a brake); in order.
// Stable at any dt: every transported value is a convex combination of old ones.
// In: state, cell info. Out: state, padding 0 / ambient.
// Twin: twin/fluid.py (advect).
#include "particles/fluid/grid.glsl"
#include "particles/fluid/info.glsl"

layout(rgba32f, binding = FLUID_IMAGE_STATE) uniform readonly image3D u_state;
layout(rgba32f, binding = FLUID_IMAGE_STATE_OUT) uniform writeonly image3D u_state_out;

#include "particles/fluid/state.glsl"

// MAX_FLUID_SOURCES comes from Python (noisefx.effects.particles.limits.GLSL_DEFINES)
#ifndef MAX_FLUID_SOURCES
#error "particles/fluid/advect.comp: MAX_FLUID_SOURCES comes from noisefx.effects.particles"
#endif
uniform int u_source_count;
uniform int u_push;              // 1: some source has a non-zero velocity
uniform vec4 u_source_sphere[MAX_FLUID_SOURCES];   // centre (simulation coordinates), radius
uniform vec4 u_source_value[MAX_FLUID_SOURCES];    // velocity (m/s), temperature
uniform float u_dt;              // seconds
uniform float u_decay;           // exp(-dissipation dt)
uniform float u_cool;            // exp(-cooling dt)
uniform float u_rate_dt;         // source_rate * dt
uniform float u_buoyancy_dt;     // buoyancy * dt
uniform float u_ambient;         // temperature of the surrounding air
uniform float u_max_speed;       // m/s

// how far source s moves a value at x towards its own this step
float source_weight(in int s, in vec3 x)
{
    vec4 ball = u_source_sphere[s];
    vec3 d = (x - ball.xyz) / ball.w;
    float q = dot(d, d);
    if (q >= 1.0) return 0.0;
    return 1.0 - exp(-u_rate_dt * (1.0 - q) * (1.0 - q));
}

float heated(in float t, in vec3 x)
{
    for (int s = 0; s < MAX_FLUID_SOURCES; ++s) {
        if (s >= u_source_count) break;
        t += source_weight(s, x) * (u_source_value[s].w - t);
    }
    return t;
}

// velocity component a at x after the sources' pushes
float pushed(in int a, in float u, in vec3 x)
{
    for (int s = 0; s < MAX_FLUID_SOURCES; ++s) {
        if (s >= u_source_count) break;
        float target = u_source_value[s][a];
        if ((target > 0.0 && u < target) || (target < 0.0 && u > target))
            u += source_weight(s, x) * (target - u);
    }
    return u;
}

// a texel of the state, unclamped: every load a free face or a fluid cell uses is inside the
// texture (the faces around a free face are); the others (beside the walls, possibly outside:
// invalid loads return 0) only feed fixed faces, which get 0. Clamping every load costs ~2x.
vec4 at(in ivec3 c)
{
    return imageLoad(u_state, c);
}

// face a of this texel: back-traced, decayed, buoyant, pushed, clamped
float face(in int a, in ivec3 c, in vec3 velocity, in float buoyant)
{
    vec3 g = vec3(c) + 0.5 - 0.5 * vec3(FLUID_AXIS[a]);     // the face's grid position
    float u = u_decay * sample_face(a, g - u_dt * velocity * u_inv_h) + buoyant;
    if (u_push != 0) u = pushed(a, u, u_lo + g * u_h);
    return clamp(u, -u_max_speed, u_max_speed);
}

void main()
{
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThan(c, u_cells))) return;
    const ivec3 X = ivec3(1, 0, 0), Y = ivec3(0, 1, 0), Z = ivec3(0, 0, 1);
    vec4 info = imageLoad(u_info, c);
    vec4 s = at(c);
    vec4 xm = at(c - X), xp = at(c + X), ym = at(c - Y), yp = at(c + Y);
    vec4 zm = at(c - Z), zp = at(c + Z);
    vec4 result = vec4(0.0, 0.0, 0.0, u_ambient);
    if (face_free(info, 0)) {
        vec3 vel = vec3(s.x, 0.25 * (xm.y + s.y + at(c - X + Y).y + yp.y),
                        0.25 * (xm.z + s.z + at(c - X + Z).z + zp.z));
        result.x = face(0, c, vel, 0.0);
    }
    if (face_free(info, 1)) {
        vec3 vel;
        float t;
        vec4 ymxp = at(c - Y + X), ymzp = at(c - Y + Z);
        if (c.y == u_cells.y) {             // the open top: its cells' faces are padding
            vel = vec3(0.5 * (ym.x + ymxp.x), s.y, 0.5 * (ym.z + ymzp.z));
            t = ym.w;
        } else {
            vel = vec3(0.25 * (ym.x + s.x + ymxp.x + xp.x), s.y,
                       0.25 * (ym.z + s.z + ymzp.z + zp.z));
            t = 0.5 * (ym.w + s.w);
        }
        float buoyant = clamp(u_buoyancy_dt * (t - u_ambient), -u_max_speed, u_max_speed);
        result.y = face(1, c, vel, buoyant);
    }
    if (face_free(info, 2)) {
        vec3 vel = vec3(0.25 * (zm.x + s.x + at(c - Z + X).x + xp.x),
                        0.25 * (zm.y + s.y + at(c - Z + Y).y + yp.y), s.z);
        result.z = face(2, c, vel, 0.0);
    }
    if (in_cells(c) && info.x < 0.5) {
        vec3 g = vec3(c) + 0.5;
        vec3 vel = 0.5 * vec3(s.x + xp.x, s.y + yp.y, s.z + zp.z);
        float t = sample_temperature(g - u_dt * vel * u_inv_h);
        result.w = heated(u_ambient + u_cool * (t - u_ambient), u_lo + g * u_h);
    }
    imageStore(u_state_out, c, result);
}
