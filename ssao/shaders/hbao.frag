// HBAO: Bavoil, Sainz and Dimitrov, "Image-Space Horizon-Based Ambient
// Occlusion" (SIGGRAPH 2008 talk). Per screen direction, march outwards
// from the pixel; each sample that rises above the horizon found so far
// raises it, and adds its rise in sine of elevation, attenuated by
// W(r) = 1 - r^2 / R^2. Elevations are measured from the tangent plane of
// the reconstructed normal, so the tangent angle t is 0; the angle bias
// lifts the starting horizon to t + bias (it hides the facets of coarse
// tessellation and depth-buffer noise).
uniform float u_angle_bias;   // radians

void main()
{
    vec3 P, N;
    if (!surface(P, N)) {
        o_ao = 1.0;
        o_normal = vec4(0.0);
        return;
    }
    float r_px = radius_px(P);
    vec2 d0 = first_direction();
    float jitter = step_jitter();
    float sin_bias = sin(u_angle_bias);
    float occlusion = 0.0;
    for (int i = 0; i < u_directions; i++) {
        float a = 2.0 * PI * float(i) / float(u_directions);
        vec2 dir = mat2(cos(a), sin(a), -sin(a), cos(a)) * d0;
        float horizon = sin_bias; // sine of the highest elevation so far
        for (int s = 0; s < u_steps; s++) {
            // Steps spread evenly over the search radius in pixels, the first
            // offset by the jitter, at least one pixel away.
            float t = (float(s) + jitter) / float(u_steps);
            vec2 uv = offset_uv(dir * max(t * r_px, 1.0));
            if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))))
                break;
            vec3 D = view_at(uv) - P;
            float dist2 = dot(D, D);
            if (dist2 > u_radius * u_radius || dist2 <= 0.0)
                continue;
            float elevation = dot(D, N) * inversesqrt(dist2);
            if (elevation > horizon) {
                occlusion += (elevation - horizon) * (1.0 - dist2 / (u_radius * u_radius));
                horizon = elevation;
            }
        }
    }
    o_ao = clamp(1.0 - occlusion / float(u_directions), 0.0, 1.0);
    o_normal = vec4(N, 1.0);
}
