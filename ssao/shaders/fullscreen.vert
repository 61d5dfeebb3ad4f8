#version 450 core
// Full-screen triangle. The vertices are sent untransformed (the write-up
// skips the matrix multiply rather than zeroing the camera matrices), so the
// AO pass still receives the projection and its inverse as uniforms.
out vec2 v_uv;
void main()
{
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    v_uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
