#version 450 core
// What HBAO and GTAO share with the design's AO pass (ao.frag): the same
// inputs, view-space positions from the depth buffer, the same normal
// reconstruction, the same 4x4 rotation noise. Prepended to hbao.frag and
// gtao.frag (the shader's line numbers continue after it).
layout(binding = 0) uniform sampler2D u_depth;
layout(binding = 1) uniform sampler2D u_noise;

uniform mat4 u_proj;
uniform mat4 u_inv_proj;
uniform vec2 u_noise_scale;   // screen size / noise size: the noise tiles the screen
uniform vec2 u_texel;         // 1 / screen size
uniform float u_radius;       // world units
uniform int u_noise_on;
uniform int u_reversed;       // reversed-Z: depth 1 at near, 0 at far, clip z in [0, 1]
uniform int u_normal_mode;    // 0 dFdx/dFdy, 1 per-axis nearest neighbour
uniform int u_directions;     // HBAO directions, GTAO slices
uniform int u_steps;          // samples per direction (HBAO) or per side (GTAO)

in vec2 v_uv;
layout(location = 0) out float o_ao;     // visibility: 1 = unoccluded
layout(location = 1) out vec4 o_normal;  // view-space reconstructed normal

const float PI = 3.14159265358979;

vec3 view_position(vec2 uv, float d)
{
    float z = u_reversed == 1 ? d : d * 2.0 - 1.0;
    vec4 p = u_inv_proj * vec4(uv * 2.0 - 1.0, z, 1.0);
    return p.xyz / p.w;
}

vec3 view_at(vec2 uv)
{
    return view_position(uv, texture(u_depth, uv).r);
}

bool is_background(float d)
{
    return u_reversed == 1 ? d <= 0.0 : d >= 1.0;
}

// The pixel's view-space position and normal, as ao.frag finds them; false
// on the background (visibility 1).
bool surface(out vec3 P, out vec3 N)
{
    float d = texture(u_depth, v_uv).r;
    P = view_position(v_uv, d);
    vec3 dx, dy;
    if (u_normal_mode == 0) {
        dx = dFdx(P);
        dy = dFdy(P);
    } else {
        vec3 l = view_at(v_uv - vec2(u_texel.x, 0.0)), r = view_at(v_uv + vec2(u_texel.x, 0.0));
        vec3 b = view_at(v_uv - vec2(0.0, u_texel.y)), t = view_at(v_uv + vec2(0.0, u_texel.y));
        dx = abs(r.z - P.z) < abs(P.z - l.z) ? r - P : P - l;
        dy = abs(t.z - P.z) < abs(P.z - b.z) ? t - P : P - b;
    }
    N = vec3(0.0, 0.0, 1.0);
    if (is_background(d))
        return false;
    vec3 n = cross(dx, dy);
    float len = length(n);
    if (len > 1e-30 && !isnan(len) && !isinf(len))
        N = n / len;
    if (dot(N, -P) < 0.0)
        N = -N;
    return true;
}

// The direction of the first screen-space direction (the noise texture's
// rotation, else the x axis) and a per-pixel offset in [0, 1) of the first
// step (interleaved gradient noise, Jimenez 2014; 0.5 without noise).
vec2 first_direction()
{
    return u_noise_on == 1 ? normalize(texture(u_noise, v_uv * u_noise_scale).xy) : vec2(1.0, 0.0);
}

float step_jitter()
{
    if (u_noise_on != 1)
        return 0.5;
    vec2 px = floor(gl_FragCoord.xy);
    return fract(52.9829189 * fract(dot(px, vec2(0.06711056, 0.00583715))));
}

// The texel centre nearest to uv: the depth there belongs to that centre,
// so a sample between centres would be reconstructed off its surface (on a
// grazing plane, by enough to occlude it).
vec2 texel_centre(vec2 uv)
{
    return (floor(uv / u_texel) + 0.5) * u_texel;
}

// How far (in pixels) the search must reach so that every point within the
// radius of P is within it: the screen radius of the sphere of that radius
// around P, bounded by its nearest depth (guarded, and at most the screen).
// Searches march in pixels, so that they are round on a non-square screen.
float radius_px(vec3 P)
{
    float z = -P.z;
    float nearest = max(z - u_radius, 0.05 * z);
    float px = u_radius * u_proj[1][1] * 0.5 / (nearest * u_texel.y);
    return min(px, 1.0 / min(u_texel.x, u_texel.y));
}

// The texture coordinate `offset` pixels from this pixel.
vec2 offset_uv(vec2 offset)
{
    return texel_centre(v_uv + offset * u_texel);
}
