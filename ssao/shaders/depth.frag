#version 450 core
// Depth pre-pass: only depth is wanted. Alpha-masked triangles lose their
// fragments where the mask cuts them: alpha = factor * texel < cutoff, the
// nearest texel, as the reference's filter (scene_mask_keeps) decides.
layout(binding = 7) uniform sampler2D u_mask;
uniform int u_masked;
uniform float u_mask_factor;
uniform float u_mask_cutoff;
in vec2 v_uv;
void main()
{
    if (u_masked != 0 && u_mask_factor * texture(u_mask, v_uv).r < u_mask_cutoff)
        discard;
}
