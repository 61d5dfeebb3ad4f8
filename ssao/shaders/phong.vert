#version 450 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
uniform mat4 u_view_proj;
out vec3 v_normal;
out vec3 v_colour;
out vec3 v_position;
void main()
{
    v_normal = a_normal;
    v_colour = a_colour;
    v_position = a_position;
    gl_Position = u_view_proj * vec4(a_position, 1.0);
}
