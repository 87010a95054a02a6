#version 410 core
// Fire unit proxy: the unit's box (local [-b, b] x [0, 1] x [-b, b] in unit heights) placed
// camera-relative; the pass draws its back faces (front faces culled), so it also covers the
// screen with the camera inside the box. Out: the camera-relative position (the view ray).
in vec3 in_corner;                  // cube corner in [-1, 1]^3

uniform mat4 u_view_projection;     // camera-relative
uniform mat3 u_rotation;            // local -> world (columns: the unit's axes)
uniform vec3 u_offset;              // unit base - camera, metres (float64 difference on the CPU)
uniform float u_height;             // H, metres
uniform float u_box_width;          // half side of the box / H (the profile's radius)

out vec3 v_rel;

void main()
{
    vec3 local = vec3(in_corner.x * u_box_width, 0.5 * (in_corner.y + 1.0),
                      in_corner.z * u_box_width);
    v_rel = u_offset + u_rotation * (local * u_height);
    gl_Position = u_view_projection * vec4(v_rel, 1.0);
}
