#version 450 core
layout(location = 0) in vec3 a_position; // relative to the scene origin
layout(location = 3) in vec2 a_uv;       // the alpha mask's texture coordinate
uniform mat4 u_view_proj;
out vec2 v_uv;
void main()
{
    v_uv = a_uv;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
