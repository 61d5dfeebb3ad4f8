#version 450 core
// Box blur of u_size x u_size texels. For an even size there is no centre
// texel: offsets run from -size/2 to size/2 - 1 (for 4: -2..+1), which
// shifts the image by half a texel towards -x, -y, as in the design.
layout(binding = 0) uniform sampler2D u_input;
uniform int u_size;
layout(location = 0) out float o_value;
void main()
{
    ivec2 size = textureSize(u_input, 0);
    ivec2 p = ivec2(gl_FragCoord.xy);
    int lo = -(u_size / 2), hi = lo + u_size - 1;
    float sum = 0.0;
    for (int y = lo; y <= hi; y++)
        for (int x = lo; x <= hi; x++)
            sum += texelFetch(u_input, clamp(p + ivec2(x, y), ivec2(0), size - 1), 0).r;
    o_value = sum / float(u_size * u_size);
}
