#version 450 core
// Temporal accumulation (render --accumulate, off in the design): this
// frame's AO blended with the last frame's result reprojected to it, as a
// TAA resolve does: the history is sampled where this pixel's surface
// point was last frame (its depth through this frame's inverse view and
// projection, then last frame's view and projection), clamped to the range
// of this frame's 3x3 neighbourhood (what keeps a disocclusion or a moved
// occluder from ghosting), and weighted 1 - alpha. Off the last frame, or
// on the first, this frame alone.
layout(binding = 0) uniform sampler2D u_current;
layout(binding = 1) uniform sampler2D u_depth;
layout(binding = 2) uniform sampler2D u_history;
uniform mat4 u_inv_view_proj;
uniform mat4 u_prev_view_proj;
uniform float u_alpha;
uniform int u_has_history;
uniform int u_reversed;
layout(location = 0) out float o_value;
void main()
{
    ivec2 size = textureSize(u_current, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    float cur = texelFetch(u_current, p, 0).r;
    float d = texelFetch(u_depth, p, 0).r;
    bool surface = u_reversed != 0 ? d > 0.0 : d < 1.0;
    if (u_has_history == 0 || !surface) {
        o_value = cur;
        return;
    }
    float lo = cur, hi = cur;
    for (int y = -1; y <= 1; y++)
        for (int x = -1; x <= 1; x++) {
            float v = texelFetch(u_current, clamp(p + ivec2(x, y), ivec2(0), size - 1), 0).r;
            lo = min(lo, v), hi = max(hi, v);
        }
    vec2 ndc = (vec2(p) + 0.5) / vec2(size) * 2.0 - 1.0;
    float z = u_reversed != 0 ? d : d * 2.0 - 1.0;
    vec4 world = u_inv_view_proj * vec4(ndc, z, 1.0);
    vec4 prev = u_prev_view_proj * vec4(world.xyz / world.w, 1.0);
    if (prev.w <= 0.0) {
        o_value = cur;
        return;
    }
    vec2 uv = prev.xy / prev.w * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) {
        o_value = cur;
        return;
    }
    float h = clamp(texture(u_history, uv).r, lo, hi);
    o_value = mix(h, cur, u_alpha);
}
