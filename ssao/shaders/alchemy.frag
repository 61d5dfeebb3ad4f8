// Alchemy AO: McGuire, Osman, Bukowski and Hennessy, "The Alchemy
// Screen-Space Ambient Obscurance Algorithm" (HPG 2011). The pixel C (its
// view-space position and normal n) reads s points P_i of the depth buffer
// in a disk of the radius's screen size about it; each adds
//     max(0, v_i . n + z_C beta) / (v_i . v_i + eps),   v_i = P_i - C,
// where z_C is C's view-space z (negative in front of the camera, so the
// bias grows with depth), and the obscurance is
//     A = max(0, 1 - (2 sigma / s) r sum)^kappa.
// Points farther than the radius r from C add nothing (the paper's
// H(r - |v_i|)). The sum has units of 1 / length: it is scaled by r, and
// eps is 1e-4 r^2 (the paper's 1e-4 at r = 1), so that a scene and its
// radius scaled together give the same image (sigma, beta and kappa are
// numbers). The points lie on a Vogel spiral (golden-angle turns, radii
// growing as the square root: even over the disk's area), turned per pixel
// by the 4x4 rotation noise and offset by the interleaved gradient noise.
uniform int u_samples;
uniform float u_sigma;
uniform float u_beta;
uniform float u_kappa;

const float GOLDEN_ANGLE = 2.39996322972865332;

void main()
{
    vec3 C, n;
    if (!surface(C, n)) {
        o_ao = 1.0;
        o_normal = vec4(0.0);
        return;
    }
    // The disk: the radius's screen size at C's depth (in pixels, at most
    // the screen).
    float r_px = min(u_radius * u_proj[1][1] * 0.5 / (-C.z * u_texel.y),
                     1.0 / min(u_texel.x, u_texel.y));
    vec2 d0 = first_direction();
    float jitter = step_jitter();
    float r2 = u_radius * u_radius, eps = 1e-4 * r2;
    float sum = 0.0;
    for (int i = 0; i < u_samples; i++) {
        float a = float(i) * GOLDEN_ANGLE;
        vec2 dir = mat2(cos(a), sin(a), -sin(a), cos(a)) * d0;
        float t = sqrt((float(i) + jitter) / float(u_samples));
        vec2 uv = offset_uv(dir * max(t * r_px, 1.0));
        if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))))
            continue;
        vec3 v = view_at(uv) - C;
        float vv = dot(v, v);
        if (vv > r2)
            continue;
        sum += max(0.0, dot(v, n) + C.z * u_beta) / (vv + eps);
    }
    float A = max(0.0, 1.0 - 2.0 * u_sigma / float(u_samples) * u_radius * sum);
    o_ao = clamp(pow(A, u_kappa), 0.0, 1.0);
    o_normal = vec4(n, 1.0);
}
