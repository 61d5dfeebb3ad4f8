#version 450 core
// The AO pass of the design (ssao/README.md), step by step.
layout(binding = 0) uniform sampler2D u_depth;
layout(binding = 1) uniform sampler2D u_noise;
layout(std430, binding = 0) readonly buffer Kernel { vec4 u_kernel[]; };

uniform mat4 u_proj;
uniform mat4 u_inv_proj;
uniform vec2 u_noise_scale;   // screen size / noise size: the noise tiles the screen
uniform vec2 u_texel;         // 1 / screen size
uniform int u_kernel_size;
uniform float u_radius;       // world units
uniform float u_bias;         // view-space depth units
uniform int u_range_mode;     // 0 smooth, 1 hard, 2 off
uniform int u_noise_on;
uniform int u_reversed;       // reversed-Z: depth 1 at near, 0 at far, clip z in [0, 1]
uniform int u_normal_mode;    // 0 dFdx/dFdy, 1 per-axis nearest neighbour
// Remedies for false occlusion, off (0) in the design: a bias that grows
// with view depth, and the kernel's origin moved along the normal.
uniform float u_bias_depth;   // bias += u_bias_depth * view depth
uniform float u_normal_offset; // origin += N * u_normal_offset * u_radius

in vec2 v_uv;
layout(location = 0) out float o_ao;     // visibility: 1 = unoccluded
layout(location = 1) out vec4 o_normal;  // view-space reconstructed normal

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

void main()
{
    float d = texture(u_depth, v_uv).r;
    bool background = u_reversed == 1 ? d <= 0.0 : d >= 1.0;
    vec3 P = view_position(v_uv, d);
    vec3 dx, dy;
    if (u_normal_mode == 0) {
        // The design: two tangents from the screen-space derivatives.
        dx = dFdx(P);
        dy = dFdy(P);
    } else {
        // Per axis, the neighbour whose depth is closer: no normals bent
        // across depth discontinuities.
        vec3 l = view_at(v_uv - vec2(u_texel.x, 0.0)), r = view_at(v_uv + vec2(u_texel.x, 0.0));
        vec3 b = view_at(v_uv - vec2(0.0, u_texel.y)), t = view_at(v_uv + vec2(0.0, u_texel.y));
        dx = abs(r.z - P.z) < abs(P.z - l.z) ? r - P : P - l;
        dy = abs(t.z - P.z) < abs(P.z - b.z) ? t - P : P - b;
    }
    if (background) {
        o_ao = 1.0;
        o_normal = vec4(0.0);
        return;
    }
    vec3 n = cross(dx, dy);
    float len = length(n);
    // Zero-length normals (silhouettes, degenerate derivatives): face the camera.
    vec3 N = len > 1e-30 && !isnan(len) && !isinf(len) ? n / len : vec3(0.0, 0.0, 1.0);
    if (dot(N, -P) < 0.0)
        N = -N;

    // Tangent basis: a noise vector made orthogonal to N (Gram-Schmidt).
    vec3 rv = u_noise_on == 1 ? vec3(texture(u_noise, v_uv * u_noise_scale).xy, 0.0)
                              : vec3(1.0, 0.0, 0.0);
    vec3 T = rv - N * dot(rv, N);
    if (dot(T, T) < 1e-12)
        T = abs(N.x) < 0.9 ? vec3(1.0, 0.0, 0.0) - N * N.x : vec3(0.0, 1.0, 0.0) - N * N.y;
    T = normalize(T);
    vec3 B = cross(N, T);
    mat3 TBN = mat3(T, B, N);

    // Zero remedies leave the design's arithmetic exactly as it was.
    float bias = u_bias_depth != 0.0 ? u_bias + u_bias_depth * -P.z : u_bias;
    vec3 O = u_normal_offset != 0.0 ? P + N * (u_normal_offset * u_radius) : P;
    float occlusion = 0.0;
    for (int i = 0; i < u_kernel_size; i++) {
        vec3 S = O + TBN * u_kernel[i].xyz * u_radius;
        vec4 clip = u_proj * vec4(S, 1.0);
        vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
        float stored = view_at(uv).z;
        float dz = max(abs(P.z - stored), 1e-30);
        float w = u_range_mode == 0 ? smoothstep(0.0, 1.0, u_radius / dz)
                : u_range_mode == 1 ? (dz < u_radius ? 1.0 : 0.0)
                                    : 1.0;
        occlusion += (stored >= S.z + bias ? 1.0 : 0.0) * w;
    }
    o_ao = 1.0 - occlusion / float(u_kernel_size);
    o_normal = vec4(N, 1.0);
}
