"""noisefx noise in your own moderngl shader: simplex3 rendered into a float texture by a program
that includes nothing of noisefx but the text of noisefx.noise.glsl, compared with the float64
twin. Run: python examples/noise_in_your_shader.py (prints the max error; exit 1 above 2e-5)."""

import sys

import moderngl
import numpy as np

import noisefx.noise

W, H, SCALE, Z, SEED = 256, 128, 1.0 / 32.0, 0.5, 7   # SCALE 2^-5: exact float32 points

ctx = moderngl.create_context(standalone=True, backend="egl", require=410)  # headless
program = ctx.program(vertex_shader="""
#version 410 core
void main() {   // one triangle over the viewport
    gl_Position = vec4(vec2(gl_VertexID & 1, gl_VertexID >> 1) * 4.0 - 1.0, 0.0, 1.0);
}""", fragment_shader=f"""
#version 410 core
{noisefx.noise.glsl("simplex3", seed=SEED)}
uniform float u_scale;
out float o_value;
void main() {{ o_value = simplex3(vec3(gl_FragCoord.xy * u_scale, {Z})); }}""")
program["u_scale"].value = SCALE
target = ctx.texture((W, H), 1, dtype="f4")
fbo = ctx.framebuffer(color_attachments=[target])
fbo.use()
ctx.vertex_array(program, []).render(moderngl.TRIANGLES, vertices=3)
gpu = np.frombuffer(fbo.read(components=1, dtype="f4"), np.float32).reshape(H, W)

# the same points on the CPU: pixel centres (row 0 = the bottom row, as gl_FragCoord)
y, x = np.mgrid[0:H, 0:W] + 0.5
points = np.stack([x * SCALE, y * SCALE, np.full_like(x, Z)], axis=-1).reshape(-1, 3)
cpu = noisefx.noise.sample("simplex3", points, seed=SEED, device="cpu").reshape(H, W)

error = float(np.abs(gpu - cpu).max())
print(f"simplex3 {W}x{H} (seed {SEED}) on {ctx.info['GL_RENDERER']}: "
      f"max |GPU - float64| = {error:.2e}")
sys.exit(0 if error <= 2e-5 else 1)
