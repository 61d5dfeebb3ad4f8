#version 450 core
// A minimal AO pass of your own (ssao/README.md, "Your own AO shader"):
// darkening by how far the four neighbours at the radius stand in front of
// the pixel, in view space. Not a good estimator, a working template: the
// inputs it may use are the ones declared below, all set by the renderer.
layout(binding = 0) uniform sampler2D u_depth;   // the depth pre-pass
uniform mat4 u_inv_proj;                          // clip -> view space
uniform vec2 u_texel;                             // 1 / screen size
uniform float u_radius;                           // world units
uniform int u_reversed;                           // reversed-Z depth
uniform float u_strength;                         // its own: uniform.u_strength=1 in the .pipe
in vec2 v_uv;
layout(location = 0) out float o_ao;              // visibility: 1 = unoccluded

vec3 view_at(vec2 uv)
{
    float d = texture(u_depth, uv).r;
    vec4 p = u_inv_proj * vec4(uv * 2.0 - 1.0, u_reversed == 1 ? d : d * 2.0 - 1.0, 1.0);
    return p.xyz / p.w;
}

void main()
{
    float d = texture(u_depth, v_uv).r;
    if (u_reversed == 1 ? d <= 0.0 : d >= 1.0) {
        o_ao = 1.0; // background
        return;
    }
    vec3 P = view_at(v_uv);
    // The radius in pixels at this depth (a perspective guess: 1 / -P.z).
    vec2 step = u_texel * clamp(u_radius / max(-P.z, 1e-6) / (2.0 * u_texel.y), 1.0, 64.0);
    float occ = 0.0;
    const vec2 dirs[4] = vec2[](vec2(1, 0), vec2(-1, 0), vec2(0, 1), vec2(0, -1));
    for (int i = 0; i < 4; i++) {
        float dz = view_at(v_uv + dirs[i] * step).z - P.z; // > 0: in front
        occ += clamp(dz / u_radius, 0.0, 1.0) * (dz < u_radius ? 1.0 : 0.0);
    }
    o_ao = clamp(1.0 - u_strength * occ / 4.0, 0.0, 1.0);
}
