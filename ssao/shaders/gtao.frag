// GTAO: Jimenez, Wu, Pesce and Jarabo, "Practical Realtime Strategies for
// Accurate Indirect Occlusion" (SIGGRAPH 2016 course). Per slice (a screen
// direction and the view vector), search the highest horizon on each side;
// the visible arc between them, weighted by the cosine to the normal
// projected into the slice, integrates in closed form (the paper's eq. 10):
// the same cosine-weighted visibility the reference estimates. Samples
// beyond the radius fade to no occlusion over the last `falloff` part of
// it. Where this differs from the paper:
// - the slices' sum is divided by the same sum with nothing occluding (the
//   horizons at the tangent plane). The paper's estimator reaches 1 on an
//   unoccluded surface only in the limit of many slices: at 2 slices, a
//   surface turned 0.6 rad from the viewer gets 0.995 to 1.16 by the
//   slices' orientation. Divided, it is 1 at any slice count;
// - no thickness heuristic (a horizon never comes back down) and no
//   temporal or spatial reuse of slices;
// - a sample counts only where it rises more than 1e-3 (in sine) above the
//   tangent plane, so that depth-buffer noise on a plane does not occlude.
uniform float u_falloff;      // fraction of the radius over which samples fade

// The cosine-weighted visible arc between horizon angles h0 <= 0 <= h1 (from
// the view vector), the normal at angle g in the slice (the paper's eq. 10).
float visible_arc(float h0, float h1, float g, float cos_g, float sin_g)
{
    return 0.25 * (-cos(2.0 * h0 - g) + cos_g + 2.0 * h0 * sin_g) +
           0.25 * (-cos(2.0 * h1 - g) + cos_g + 2.0 * h1 * sin_g);
}

void main()
{
    vec3 P, N;
    if (!surface(P, N)) {
        o_ao = 1.0;
        o_normal = vec4(0.0);
        return;
    }
    vec3 V = normalize(-P);
    float r_px = radius_px(P);
    vec2 d0 = first_direction();
    float jitter = step_jitter();
    float fall_from = u_radius * (1.0 - u_falloff);
    float visibility = 0.0, unoccluded = 0.0;
    for (int i = 0; i < u_directions; i++) {
        float a = PI * float(i) / float(u_directions);
        vec2 dir = mat2(cos(a), sin(a), -sin(a), cos(a)) * d0;
        // The slice's plane holds V and the view-space direction of dir.
        vec3 sdir = normalize(vec3(dir, 0.0) - V * dot(vec3(dir, 0.0), V));
        vec3 axis = cross(sdir, V);
        vec3 np = N - axis * dot(N, axis);          // the normal in the slice
        float np_len = length(np);
        if (np_len < 1e-6)
            continue; // the slice holds no part of the hemisphere's weight
        float cos_n = clamp(dot(np, V) / np_len, -1.0, 1.0);
        float gamma = sign(dot(np, sdir)) * acos(cos_n); // normal's angle from V
        // Horizons (cosines to V) on the negative and positive side.
        float h_cos[2] = float[2](-1.0, -1.0);
        for (int side = 0; side < 2; side++) {
            vec2 sd = side == 0 ? -dir : dir;
            for (int s = 0; s < u_steps; s++) {
                float t = (float(s) + jitter) / float(u_steps);
                vec2 uv = offset_uv(sd * max(t * r_px, 1.0));
                if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))))
                    break;
                vec3 D = view_at(uv) - P;
                float dist = length(D);
                if (dist <= 0.0 || dot(D, N) <= 1e-3 * dist)
                    continue;
                float c = dot(D, V) / dist;
                // Linear falloff to no occlusion (cosine -1) at the radius.
                float w = clamp((u_radius - dist) / max(u_radius - fall_from, 1e-30), 0.0, 1.0);
                h_cos[side] = max(h_cos[side], mix(-1.0, c, w));
            }
        }
        // Horizon angles, clamped to the hemisphere around the normal.
        float h0 = gamma + max(-acos(h_cos[0]) - gamma, -PI / 2.0);
        float h1 = gamma + min(acos(h_cos[1]) - gamma, PI / 2.0);
        float sin_g = sin(gamma);
        visibility += np_len * visible_arc(h0, h1, gamma, cos_n, sin_g);
        // The same with the horizons at the tangent plane (the clamps' own
        // values, so that an unoccluded slice gives the same bits).
        unoccluded += np_len * visible_arc(gamma + -PI / 2.0, gamma + PI / 2.0, gamma, cos_n, sin_g);
    }
    o_ao = unoccluded > 0.0 ? clamp(visibility / unoccluded, 0.0, 1.0) : 1.0;
    o_normal = vec4(N, 1.0);
}
