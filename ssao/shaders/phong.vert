#version 450 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
layout(location = 3) in vec2 a_uv;
uniform mat4 u_view_proj;
out vec3 v_normal;
out vec3 v_colour;
out vec3 v_position;
out vec2 v_uv;
void main()
{
    v_normal = a_normal;
    v_colour = a_colour;
    v_position = a_position;
    v_uv = a_uv;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
