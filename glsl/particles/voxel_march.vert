#version 430 core
// particles/voxel_march.vert - the voxel march's proxy: the box of voxels the splat touched
// (VoxelBounds, widened by the trilinear lookup's half voxel, inside the grid), camera-relative;
// the pass draws its back faces (front faces culled), so it also covers the screen with the
// camera inside. No live particle (min > max): every corner at one point, nothing drawn.
// Out: the camera-relative position (the view ray) and the box in grid coordinates.
in vec3 in_corner;                  // cube corner in [-1, 1]^3

layout(std140) uniform VoxelBox { uvec4 u_box_lo; uvec4 u_box_hi; };  // voxel indices

uniform mat4 u_view_projection;     // camera-relative
uniform vec3 u_offset;              // the grid's lower corner - camera, metres (float64 on CPU)
uniform vec3 u_h;                   // voxel size, metres
uniform vec3 u_cells;

flat out vec3 v_box_lo;             // grid coordinates (voxels)
flat out vec3 v_box_hi;
out vec3 v_rel;

void main()
{
    vec3 lo = max(vec3(u_box_lo.xyz) - 0.5, vec3(0.0));
    vec3 hi = min(vec3(u_box_hi.xyz) + 1.5, u_cells);
    if (any(greaterThan(u_box_lo.xyz, u_box_hi.xyz))) hi = lo;    // empty: degenerate box
    v_box_lo = lo;
    v_box_hi = hi;
    vec3 g = mix(lo, hi, 0.5 * in_corner + 0.5);
    v_rel = u_offset + g * u_h;
    gl_Position = u_view_projection * vec4(v_rel, 1.0);
}
