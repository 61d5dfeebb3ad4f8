#version 450 core
// The forward Phong pass, sampling the AO map at the fragment's screen UV:
// ambient * AO, diffuse * mix(1, AO, k) (not physically correct; some SSAO
// implementations do it so that a strong light still shows some AO).
layout(binding = 0) uniform sampler2D u_ao;
uniform int u_ao_on;
uniform float u_diffuse_k;
uniform vec3 u_light_dir;   // towards the light, world space
uniform vec3 u_eye;
uniform vec2 u_viewport;
in vec3 v_normal;
in vec3 v_colour;
in vec3 v_position;
in vec2 v_uv;
// Alpha masks: cut as the depth pre-pass cuts them (depth.frag).
layout(binding = 7) uniform sampler2D u_mask;
uniform int u_masked;
uniform float u_mask_factor;
uniform float u_mask_cutoff;
layout(location = 0) out vec4 o_colour;
void main()
{
    if (u_masked != 0 && u_mask_factor * texture(u_mask, v_uv).r < u_mask_cutoff)
        discard;
    float ao = u_ao_on == 1 ? texture(u_ao, gl_FragCoord.xy / u_viewport).r : 1.0;
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_position);
    if (dot(n, v) < 0.0)
        n = -n;
    float diff = max(dot(n, u_light_dir), 0.0);
    float spec = pow(max(dot(reflect(-u_light_dir, n), v), 0.0), 32.0);
    vec3 c = 0.35 * v_colour * ao + 0.65 * v_colour * diff * mix(1.0, ao, u_diffuse_k) + 0.1 * spec;
    o_colour = vec4(c, 1.0);
}
